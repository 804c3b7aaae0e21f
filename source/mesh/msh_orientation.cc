#include <array>
#include <fstream>
#include <hyfrac/base/input_error.h>
#include <hyfrac/mesh/msh_orientation.h>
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
            std::unordered_map<long, Point> &nodes,
            std::vector<Tetrahedron>        &tets)
    {
      if (!seek(in, "$Nodes"))
        return false;
      long n;
      in >> n;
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
            std::unordered_map<long, Point> &nodes,
            std::vector<Tetrahedron>        &tets)
    {
      if (!seek(in, "$Nodes"))
        return false;
      long blocks, n, min_tag, max_tag;
      in >> blocks >> n >> min_tag >> max_tag;
      for (long b = 0; b < blocks && in; ++b)
      {
        long dim, entity, parametric, count;
        in >> dim >> entity >> parametric >> count;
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
      std::string line;
      for (long b = 0; b < blocks && in; ++b)
      {
        long dim, entity, type, count;
        in >> dim >> entity >> type >> count;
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
  check_msh_orientation(const std::string &file_name,
                        const std::string &body_name)
  {
    std::ifstream in(file_name);
    if (!in || !seek(in, "$MeshFormat"))
      return;
    double      version = 0;
    int         binary  = 0;
    std::string line;
    in >> version >> binary;
    std::getline(in, line);
    if (binary != 0)
      return;

    std::unordered_map<long, Point> nodes;
    std::vector<Tetrahedron>        tets;
    const bool                      ok
      = version < 3 ? read_v2(in, nodes, tets) : read_v4(in, nodes, tets);
    if (!ok)
      return;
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
        message << "body '" << body_name << "' (" << file_name << "): element "
                << t << " (gmsh tag " << tets[t].tag
                << ") is inverted (signed volume " << volume << ")";
        throw InputError(message.str());
      }
    }
  }
} // namespace hyfrac
