#include <cstdint>
#include <cstring>
#include <hyfrac/output/vtu_writer.h>
#include <sstream>

namespace hyfrac
{
  namespace
  {
    const char *header = "<?xml version=\"1.0\"?>\n"
                         "<!-- written by hyfrac -->\n";

    std::string
    component_names(const unsigned int components)
    {
      if (components != 6)
        return "";
      return " ComponentName0=\"XX\" ComponentName1=\"YY\" "
             "ComponentName2=\"ZZ\" ComponentName3=\"XY\" "
             "ComponentName4=\"YZ\" ComponentName5=\"XZ\"";
    }

    // Appended data: for each array a 64-bit byte count, then the bytes.
    class Appender
    {
    public:
      template <typename T>
      std::uint64_t
      add(const std::vector<T> &values)
      {
        const std::uint64_t offset = data.size();
        const std::uint64_t bytes  = values.size() * sizeof(T);
        data.append(reinterpret_cast<const char *>(&bytes), sizeof(bytes));
        data.append(reinterpret_cast<const char *>(values.data()), bytes);
        return offset;
      }
      std::string data;
    };
  } // namespace

  std::string
  vtu_contents(const std::vector<double>                      &points,
               const std::vector<std::array<unsigned int, 4>> &cells,
               const std::vector<VtuField>                    &point_data,
               const std::vector<VtuField>                    &cell_data)
  {
    Appender           appended;
    std::ostringstream xml;
    xml << header
        << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
           "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
        << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << points.size() / 3
        << "\" NumberOfCells=\"" << cells.size() << "\">\n";

    xml << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" "
           "format=\"appended\" offset=\""
        << appended.add(points) << "\"/>\n</Points>\n";

    std::vector<std::int64_t> connectivity, offsets;
    connectivity.reserve(4 * cells.size());
    offsets.reserve(cells.size());
    for (const auto &c : cells)
    {
      connectivity.insert(connectivity.end(), c.begin(), c.end());
      offsets.push_back(connectivity.size());
    }
    const std::vector<std::uint8_t> types(cells.size(), 10); // VTK_TETRA
    xml << "<Cells>\n"
        << "<DataArray type=\"Int64\" Name=\"connectivity\" "
           "format=\"appended\" offset=\""
        << appended.add(connectivity) << "\"/>\n"
        << "<DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" "
           "offset=\""
        << appended.add(offsets) << "\"/>\n"
        << "<DataArray type=\"UInt8\" Name=\"types\" format=\"appended\" "
           "offset=\""
        << appended.add(types) << "\"/>\n</Cells>\n";

    const auto write_fields
      = [&](const char *tag, const std::vector<VtuField> &fields)
    {
      xml << "<" << tag << ">\n";
      for (const auto &f : fields)
        xml << "<DataArray type=\"Float64\" Name=\"" << f.name
            << "\" NumberOfComponents=\"" << f.components << "\""
            << component_names(f.components) << " format=\"appended\" offset=\""
            << appended.add(f.values) << "\"/>\n";
      xml << "</" << tag << ">\n";
    };
    write_fields("PointData", point_data);
    write_fields("CellData", cell_data);
    xml << "</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_";
    std::string result = xml.str();
    result += appended.data;
    result += "\n</AppendedData>\n</VTKFile>\n";
    return result;
  }

  std::string
  pvtu_contents(const std::vector<std::string> &pieces,
                const std::vector<VtuField>    &point_data,
                const std::vector<VtuField>    &cell_data)
  {
    std::ostringstream xml;
    xml << header
        << "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" "
           "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
        << "<PUnstructuredGrid GhostLevel=\"0\">\n"
        << "<PPoints><PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>"
           "</PPoints>\n";
    const auto write_fields
      = [&](const char *tag, const std::vector<VtuField> &fields)
    {
      xml << "<" << tag << ">\n";
      for (const auto &f : fields)
        xml << "<PDataArray type=\"Float64\" Name=\"" << f.name
            << "\" NumberOfComponents=\"" << f.components << "\""
            << component_names(f.components) << "/>\n";
      xml << "</" << tag << ">\n";
    };
    write_fields("PPointData", point_data);
    write_fields("PCellData", cell_data);
    for (const auto &p : pieces)
      xml << "<Piece Source=\"" << p << "\"/>\n";
    xml << "</PUnstructuredGrid>\n</VTKFile>\n";
    return xml.str();
  }
} // namespace hyfrac
