#include <array>
#include <charconv>
#include <cmath>
#include <deal.II/base/utilities.h>
#include <filesystem>
#include <fstream>
#include <hyfrac/base/input_error.h>
#include <hyfrac/mesh/mesh_checks.h>
#include <hyfrac/mesh/msh_file.h>
#include <limits>
#include <set>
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

    /// The nodes of the gmsh element types hyfrac reads: points, lines,
    /// triangles (boundary faces) and linear tetrahedra; 0 for any other.
    unsigned int
    nodes_of_type(const long type)
    {
      switch (type)
      {
        case 15:
          return 1;
        case 1:
          return 2;
        case 2:
          return 3;
        case 4:
          return 4;
        default:
          return 0;
      }
    }

    /**
     * Reads a .msh file line by line and number by number, refusing with
     * file and line whatever is not as gmsh writes it: deal.II's reader
     * trusts the counts and writes past its arrays where they do not hold.
     */
    class MshReader
    {
    public:
      /// @p in has been read up to line @p lines_read.
      MshReader(std::istream      &in,
                const std::string &name,
                const unsigned int lines_read)
          : in(in)
          , name(name)
          , number(lines_read)
      {
      }

      /// The next line's fields (none for an empty line); fails at the end.
      const std::vector<std::string> &
      fields()
      {
        std::string line;
        if (!std::getline(in, line))
          fail("the file ends here (cut short?)");
        ++number;
        if (!line.empty() && line.back() == '\r')
          line.pop_back();
        std::istringstream split(line);
        current.clear();
        for (std::string f; split >> f;)
          current.push_back(f);
        return current;
      }

      /// The next line, which must be @p word alone.
      void
      expect(const std::string &word)
      {
        const auto &f = fields();
        if (f.size() != 1 || f[0] != word)
          fail("expected " + word);
      }

      /// The next line's fields, which must be @p n.
      const std::vector<std::string> &
      fields(const std::size_t n, const std::string &what)
      {
        const auto &f = fields();
        if (f.size() != n)
          fail("expected " + std::to_string(n) + " numbers (" + what
               + "), found " + std::to_string(f.size()));
        return f;
      }

      long
      integer(const std::string &field, const long lowest = 0)
      {
        long        value = 0;
        const auto *end   = field.data() + field.size();
        const auto  r     = std::from_chars(field.data(), end, value);
        if (r.ec != std::errc() || r.ptr != end || value < lowest)
          fail("'" + field + "' is not an integer of at least "
               + std::to_string(lowest));
        return value;
      }

      double
      real(const std::string &field)
      {
        char        *end   = nullptr;
        const double value = std::strtod(field.c_str(), &end);
        if (end != field.c_str() + field.size() || !std::isfinite(value))
          fail("'" + field + "' is not a finite number");
        return value;
      }

      /// Skips a section the checks do not read, up to its end line.
      void
      skip_to(const std::string &end_word)
      {
        while (true)
        {
          const auto &f = fields();
          if (f.size() == 1 && f[0] == end_word)
            return;
        }
      }

      [[noreturn]] void
      fail(const std::string &what) const
      {
        throw InputError(name + ", line " + std::to_string(number) + ": "
                         + what);
      }

    private:
      std::istream            &in;
      const std::string       &name;
      unsigned int             number;
      std::vector<std::string> current;
    };

    /// A count announced by the file: at most what @p size bytes can hold.
    long
    count(MshReader         &reader,
          const std::string &field,
          const char        *what,
          const std::size_t  size)
    {
      const long n = reader.integer(field);
      if (static_cast<std::size_t>(n) > size)
        reader.fail("announces " + std::to_string(n) + " " + what
                    + ", more than a file of " + std::to_string(size)
                    + " bytes can hold (is it corrupt?)");
      return n;
    }

    /// The $Entities section of format 4.1 (after its first line): each
    /// entity's line must have the fields its counts announce.
    void
    read_entities(MshReader                     &reader,
                  const std::size_t              size,
                  std::array<std::set<long>, 4> &entities)
    {
      const auto &first = reader.fields(4, "the entities per dimension");
      std::array<long, 4> n;
      for (unsigned int d = 0; d < 4; ++d)
        n[d] = count(reader, first[d], "entities", size);
      for (unsigned int d = 0; d < 4; ++d)
        for (long i = 0; i < n[d]; ++i)
        {
          const auto &f = reader.fields();
          // tag, a point (3) or a box (6), physical tags, bounding entities
          const std::size_t coordinates = d == 0 ? 3 : 6;
          if (f.size() < 2 + coordinates)
            reader.fail("an entity's line is too short");
          entities[d].insert(reader.integer(f[0], 1));
          for (std::size_t k = 1; k <= coordinates; ++k)
            reader.real(f[k]);
          const std::size_t physical   = 1 + coordinates;
          const long        n_physical = reader.integer(f[physical]);
          std::size_t       expected   = physical + 1 + n_physical;
          if (d > 0)
          {
            if (f.size() <= expected)
              reader.fail("an entity's line is too short");
            expected += 1 + reader.integer(f[expected]);
          }
          if (f.size() != expected)
            reader.fail("an entity's line has " + std::to_string(f.size())
                        + " fields, its counts say "
                        + std::to_string(expected));
          for (std::size_t k = physical + 1; k < f.size(); ++k)
            reader.integer(f[k], -std::numeric_limits<long>::max());
        }
      reader.expect("$EndEntities");
    }

    /// The sections before $Nodes: the format line is read; reads up to and
    /// including the line $Nodes, with $PhysicalNames checked, $Entities
    /// (4.1: required) read into @p entities, others refused.
    void
    read_preamble(MshReader                     &reader,
                  const bool                     v4,
                  const std::size_t              size,
                  std::array<std::set<long>, 4> &entities)
    {
      reader.expect("$EndMeshFormat");
      bool has_entities = false;
      while (true)
      {
        const auto       &f       = reader.fields();
        const std::string section = f.size() == 1 ? f[0] : "";
        if (section == "$Nodes")
          break;
        if (section == "$PhysicalNames")
        {
          const long n
            = count(reader, reader.fields(1, "the count")[0], "names", size);
          for (long i = 0; i < n; ++i)
          {
            const auto &g = reader.fields();
            if (g.size() < 3)
              reader.fail("expected a dimension, a tag and a name");
            if (reader.integer(g[0]) > 3)
              reader.fail("a physical name of dimension " + g[0]);
            reader.integer(g[1], 1);
          }
          reader.expect("$EndPhysicalNames");
        }
        else if (section == "$Entities" && v4)
        {
          read_entities(reader, size, entities);
          has_entities = true;
        }
        else
          reader.fail("expected $Nodes"
                      + std::string(v4 && !has_entities ? " or $Entities" : "")
                      + (section.empty() ? "" : ", found " + section));
      }
      if (v4 && !has_entities)
        reader.fail("a format 4.1 file needs its $Entities before $Nodes");
    }

    /// The nodes of format 2.x, after the line $Nodes.
    void
    read_nodes_v2(MshReader                       &reader,
                  const std::size_t                size,
                  std::unordered_map<long, Point> &nodes)
    {
      const long n
        = count(reader, reader.fields(1, "the count")[0], "nodes", size);
      for (long i = 0; i < n; ++i)
      {
        const auto &f   = reader.fields(4, "a tag and three coordinates");
        const long  tag = reader.integer(f[0], 1);
        if (!nodes
               .emplace(tag,
                        Point{{reader.real(f[1]),
                               reader.real(f[2]),
                               reader.real(f[3])}})
               .second)
          reader.fail("node " + f[0] + " appears twice");
      }
      reader.expect("$EndNodes");
    }

    /// The nodes of format 4.1, after the line $Nodes, in blocks of an
    /// entity each (all tags, then all coordinates).
    void
    read_nodes_v4(MshReader                           &reader,
                  const std::size_t                    size,
                  const std::array<std::set<long>, 4> &entities,
                  std::unordered_map<long, Point>     &nodes)
    {
      const auto &header = reader.fields(4,
                                         "blocks, nodes, smallest and "
                                         "largest tag");
      const long  blocks = count(reader, header[0], "node blocks", size);
      const long  total  = count(reader, header[1], "nodes", size);
      long        found  = 0;
      for (long b = 0; b < blocks; ++b)
      {
        const auto &h   = reader.fields(4,
                                      "a node block's dimension, entity, "
                                        "parametric flag and count");
        const long  dim = reader.integer(h[0]);
        if (dim > 3 || entities[dim].count(reader.integer(h[1], 1)) == 0)
          reader.fail("a node block of an entity the file does not have");
        const long parametric = reader.integer(h[2]);
        if (parametric > 1)
          reader.fail("the parametric flag must be 0 or 1");
        const long n = count(reader, h[3], "nodes", size);
        found += n;
        if (found > total)
          reader.fail("the node blocks hold more nodes than the "
                      + std::to_string(total) + " announced");
        std::vector<long> tags(n);
        for (long &t : tags)
          t = reader.integer(reader.fields(1, "a node tag")[0], 1);
        const std::size_t fields = 3 + (parametric ? dim : 0);
        for (long i = 0; i < n; ++i)
        {
          const auto &f = reader.fields(fields, "a node's coordinates");
          if (!nodes
                 .emplace(tags[i],
                          Point{{reader.real(f[0]),
                                 reader.real(f[1]),
                                 reader.real(f[2])}})
                 .second)
            reader.fail("node " + std::to_string(tags[i]) + " appears twice");
        }
      }
      if (found != total)
        reader.fail("the node blocks hold " + std::to_string(found)
                    + " nodes, not the " + std::to_string(total)
                    + " announced");
      reader.expect("$EndNodes");
    }

    /// One element's fields from @p first on: its nodes, which must exist;
    /// a tetrahedron into @p tets.
    void
    read_element_nodes(MshReader                             &reader,
                       const std::vector<std::string>        &f,
                       const std::size_t                      first,
                       const long                             tag,
                       const long                             type,
                       const std::unordered_map<long, Point> &nodes,
                       std::vector<Tetrahedron>              &tets)
    {
      Tetrahedron tet{tag, {}};
      for (std::size_t k = first; k < f.size(); ++k)
      {
        const long node = reader.integer(f[k], 1);
        if (nodes.count(node) == 0)
          reader.fail("element " + std::to_string(tag) + " names node " + f[k]
                      + ", which the file does not have");
        if (type == 4)
          tet.nodes[k - first] = node;
      }
      if (type == 4)
        tets.push_back(tet);
    }

    /// The type's nodes, or a failure naming it.
    unsigned int
    element_nodes(MshReader &reader, const long type, const long tag)
    {
      const unsigned int n = nodes_of_type(type);
      if (n == 0)
        reader.fail("element " + std::to_string(tag) + " is of gmsh type "
                    + std::to_string(type)
                    + ": hyfrac reads linear tetrahedra (4), with "
                      "triangles (2), lines (1) and points (15)");
      return n;
    }

    /// The elements of format 2.x, after the line $Elements.
    void
    read_elements_v2(MshReader                             &reader,
                     const std::size_t                      size,
                     const std::unordered_map<long, Point> &nodes,
                     std::vector<Tetrahedron>              &tets)
    {
      const long n
        = count(reader, reader.fields(1, "the count")[0], "elements", size);
      for (long i = 0; i < n; ++i)
      {
        const auto &f = reader.fields();
        if (f.size() < 3)
          reader.fail("expected an element's tag, type and tag count");
        const long        tag    = reader.integer(f[0], 1);
        const long        type   = reader.integer(f[1]);
        const long        n_tags = reader.integer(f[2]);
        const std::size_t first  = 3 + n_tags;
        if (f.size() != first + element_nodes(reader, type, tag))
          reader.fail("element " + f[0] + " has " + std::to_string(f.size())
                      + " fields, its type and tag count say "
                      + std::to_string(first + nodes_of_type(type)));
        for (std::size_t k = 3; k < first; ++k)
          reader.integer(f[k], -std::numeric_limits<long>::max());
        read_element_nodes(reader, f, first, tag, type, nodes, tets);
      }
      reader.expect("$EndElements");
    }

    /// The elements of format 4.1, after the line $Elements, in blocks of
    /// an entity and a type each.
    void
    read_elements_v4(MshReader                             &reader,
                     const std::size_t                      size,
                     const std::array<std::set<long>, 4>   &entities,
                     const std::unordered_map<long, Point> &nodes,
                     std::vector<Tetrahedron>              &tets)
    {
      const auto &header = reader.fields(4,
                                         "blocks, elements, smallest and "
                                         "largest tag");
      const long  blocks = count(reader, header[0], "element blocks", size);
      const long  total  = count(reader, header[1], "elements", size);
      long        found  = 0;
      for (long b = 0; b < blocks; ++b)
      {
        const auto &h   = reader.fields(4,
                                      "an element block's dimension, "
                                        "entity, type and count");
        const long  dim = reader.integer(h[0]);
        if (dim > 3 || entities[dim].count(reader.integer(h[1], 1)) == 0)
          reader.fail("an element block of an entity the file does not have");
        const long type = reader.integer(h[2]);
        const long n    = count(reader, h[3], "elements", size);
        found += n;
        if (found > total)
          reader.fail("the element blocks hold more elements than the "
                      + std::to_string(total) + " announced");
        for (long i = 0; i < n; ++i)
        {
          const auto &f   = reader.fields();
          const long  tag = f.empty() ? 0 : reader.integer(f[0], 1);
          if (f.size() != 1 + element_nodes(reader, type, tag))
            reader.fail("element " + std::to_string(tag) + " has "
                        + std::to_string(f.size()) + " fields, its type says "
                        + std::to_string(1 + nodes_of_type(type)));
          read_element_nodes(reader, f, 1, tag, type, nodes, tets);
        }
      }
      if (found != total)
        reader.fail("the element blocks hold " + std::to_string(found)
                    + " elements, not the " + std::to_string(total)
                    + " announced");
      reader.expect("$EndElements");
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
    if (!std::getline(in, line) || line.compare(0, 11, "$MeshFormat") != 0
        || dealii::Utilities::trim(line) != "$MeshFormat")
      throw InputError(name
                       + ": is not a gmsh .msh file (its first line is not "
                         "$MeshFormat)");
    MshReader    reader(in, name, 1);
    const auto  &format  = reader.fields(3, "version, file type, data size");
    const double version = reader.real(format[0]);
    if (reader.integer(format[1]) != 0)
      throw InputError(name
                       + ": is a binary .msh file; hyfrac reads ASCII ones "
                         "(gmsh -format msh41, without -bin)");
    if (!(version >= 2 && version < 3) && !(version >= 4.1 && version < 4.2))
      throw InputError(name + ": is of .msh format " + format[0]
                       + "; hyfrac reads 2.x and 4.1");
    check_text(file_name, name);

    const bool                    v4   = version >= 4;
    const std::size_t             size = std::filesystem::file_size(file_name);
    std::array<std::set<long>, 4> entities;
    std::unordered_map<long, Point> nodes;
    std::vector<Tetrahedron>        tets;
    read_preamble(reader, v4, size, entities);
    if (v4)
      read_nodes_v4(reader, size, entities, nodes);
    else
      read_nodes_v2(reader, size, nodes);
    reader.expect("$Elements");
    if (v4)
      read_elements_v4(reader, size, entities, nodes, tets);
    else
      read_elements_v2(reader, size, nodes, tets);
    if (tets.empty())
      throw InputError(name + ": has no tetrahedra");
    if (const std::string why = memory_shortfall(tets.size()); !why.empty())
      throw InputError(name + ": " + why);
    for (unsigned int t = 0; t < tets.size(); ++t)
    {
      Point x[4];
      for (unsigned int v = 0; v < 4; ++v)
      {
        x[v] = nodes.at(tets[t].nodes[v]); // read_element_nodes() checked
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
