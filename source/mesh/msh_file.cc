#include <array>
#include <filesystem>
#include <fstream>
#include <hyfrac/base/input_error.h>
#include <hyfrac/mesh/mesh_checks.h>
#include <hyfrac/mesh/msh_file.h>
#include <sstream>
#include <unordered_map>
#include <vector>

namespace hyfrac
{
  namespace
  {
    using Point = std::array<double, 3>;

    struct Tetrahedron
    {
      long                tag;
      std::array<long, 4> nodes;
    };

    /// What the checks name: "body 'b' (file.msh)".
    std::string
    name_of(const std::string &body_name, const std::string &file_name)
    {
      return "body '" + body_name + "' (" + file_name + ")";
    }

    /// Throws if a section announces more @p what than a file of
    /// @p file_size bytes can hold (each takes more than a byte).
    void
    check_count(const long         count,
                const char        *what,
                const std::size_t  file_size,
                const std::string &name)
    {
      if (count < 0 || static_cast<std::size_t>(count) > file_size)
        throw InputError(name + ": announces " + std::to_string(count) + " "
                         + what + ", more than a file of "
                         + std::to_string(file_size)
                         + " bytes can hold (is it corrupt?)");
    }

    /// Throws, naming the first offending byte's offset but not the byte,
    /// if the file holds a control character other than a tab or a line
    /// end.
    void
    check_text(const std::string &file_name, const std::string &name)
    {
      std::ifstream in(file_name, std::ios::binary);
      char          buffer[1 << 16];
      std::size_t   offset = 0;
      while (in.read(buffer, sizeof buffer) || in.gcount() > 0)
      {
        for (std::streamsize i = 0; i < in.gcount(); ++i)
        {
          const auto c = static_cast<unsigned char>(buffer[i]);
          if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
            throw InputError(
              name + ": holds a byte that is not text (at offset "
              + std::to_string(offset + i) + "): not an ASCII .msh file");
        }
        offset += in.gcount();
      }
    }

    // Advances @p in past the line "$Section"; false at the end of the file.
    bool
    seek(std::istream &in, const std::string &section)
    {
      std::string line;
      while (std::getline(in, line))
        if (line.compare(0, section.size(), section) == 0)
          return true;
      return false;
    }

    bool
    read_v2(std::istream                    &in,
            const std::size_t                size,
            const std::string               &name,
            std::unordered_map<long, Point> &nodes,
            std::vector<Tetrahedron>        &tets)
    {
      if (!seek(in, "$Nodes"))
        return false;
      long n = 0;
      in >> n;
      check_count(n, "nodes", size, name);
      for (long i = 0; i < n && in; ++i)
      {
        long  tag;
        Point p;
        in >> tag >> p[0] >> p[1] >> p[2];
        nodes[tag] = p;
      }
      if (!seek(in, "$Elements"))
        return false;
      in >> n;
      check_count(n, "elements", size, name);
      std::string line;
      std::getline(in, line);
      for (long i = 0; i < n && std::getline(in, line); ++i)
      {
        std::istringstream fields(line);
        long               tag, type, n_tags, skip;
        fields >> tag >> type >> n_tags;
        for (long t = 0; t < n_tags; ++t)
          fields >> skip;
        if (type == 4)
        {
          Tetrahedron tet{tag, {}};
          for (long &node : tet.nodes)
            fields >> node;
          tets.push_back(tet);
        }
      }
      return bool(in);
    }

    bool
    read_v4(std::istream                    &in,
            const std::size_t                size,
            const std::string               &name,
            std::unordered_map<long, Point> &nodes,
            std::vector<Tetrahedron>        &tets)
    {
      if (!seek(in, "$Nodes"))
        return false;
      long blocks = 0, n = 0, min_tag, max_tag;
      in >> blocks >> n >> min_tag >> max_tag;
      check_count(blocks, "node blocks", size, name);
      check_count(n, "nodes", size, name);
      for (long b = 0; b < blocks && in; ++b)
      {
        long dim, entity, parametric, count = 0;
        in >> dim >> entity >> parametric >> count;
        check_count(count, "nodes in a block", size, name);
        std::vector<long> tags(count);
        for (long &t : tags)
          in >> t;
        for (long i = 0; i < count; ++i)
        {
          Point p;
          in >> p[0] >> p[1] >> p[2];
          double u;
          for (long k = 0; k < parametric * dim; ++k)
            in >> u;
          nodes[tags[i]] = p;
        }
      }
      if (!seek(in, "$Elements"))
        return false;
      in >> blocks >> n >> min_tag >> max_tag;
      check_count(blocks, "element blocks", size, name);
      check_count(n, "elements", size, name);
      std::string line;
      for (long b = 0; b < blocks && in; ++b)
      {
        long dim, entity, type, count = 0;
        in >> dim >> entity >> type >> count;
        check_count(count, "elements in a block", size, name);
        std::getline(in, line);
        for (long i = 0; i < count && std::getline(in, line); ++i)
          if (type == 4)
          {
            std::istringstream fields(line);
            Tetrahedron        tet;
            fields >> tet.tag;
            for (long &node : tet.nodes)
              fields >> node;
            tets.push_back(tet);
          }
      }
      return bool(in);
    }
  } // namespace

  void
  check_msh_file(const std::string &file_name, const std::string &body_name)
  {
    const std::string name = name_of(body_name, file_name);
    std::ifstream     in(file_name);
    std::string       line;
    if (!in)
      return; // GridIn says it cannot open it
    if (!std::getline(in, line) || line.compare(0, 11, "$MeshFormat") != 0)
      throw InputError(name
                       + ": is not a gmsh .msh file (its first line is not "
                         "$MeshFormat)");
    double version = 0;
    int    binary  = 0;
    in >> version >> binary;
    std::getline(in, line);
    if (binary != 0)
      throw InputError(name
                       + ": is a binary .msh file; hyfrac reads ASCII ones "
                         "(gmsh -format msh41, without -bin)");
    if (!(version >= 2 && version < 3) && !(version >= 4.1 && version < 4.2))
      throw InputError(name + ": is of .msh format " + std::to_string(version)
                       + "; hyfrac reads 2.x and 4.1");
    check_text(file_name, name);

    const std::size_t size = std::filesystem::file_size(file_name);
    std::unordered_map<long, Point> nodes;
    std::vector<Tetrahedron>        tets;
    const bool ok = version < 3 ? read_v2(in, size, name, nodes, tets)
                                : read_v4(in, size, name, nodes, tets);
    if (!ok)
      return;
    if (const std::string why = memory_shortfall(tets.size()); !why.empty())
      throw InputError(name + ": " + why);
    for (unsigned int t = 0; t < tets.size(); ++t)
    {
      Point x[4];
      for (unsigned int v = 0; v < 4; ++v)
      {
        const auto it = nodes.find(tets[t].nodes[v]);
        if (it == nodes.end())
          return; // GridIn will complain about the missing node
        x[v] = it->second;
      }
      double e[3][3];
      for (unsigned int b = 0; b < 3; ++b)
        for (unsigned int i = 0; i < 3; ++i)
          e[b][i] = x[b + 1][i] - x[0][i];
      const double volume
        = (e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1])
           - e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0])
           + e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]))
          / 6;
      if (volume < 0)
      {
        std::ostringstream message;
        message << name << ": element " << t << " (gmsh tag " << tets[t].tag
                << ") is inverted (signed volume " << volume << ")";
        throw InputError(message.str());
      }
    }
  }
} // namespace hyfrac
