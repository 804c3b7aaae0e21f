#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <hdf5.h>
#include <hyfrac/base/input_error.h>
#include <hyfrac/base/numbered_files.h>
#include <hyfrac/output/snapshot.h>
#include <mutex>
#include <type_traits>

namespace hyfrac
{
  namespace
  {
    // Debian's HDF5 is not built thread-safe: one call at a time.
    std::mutex hdf5_mutex;

    // The HDF5 C interface directly: deal.II's wrapper checks its return
    // codes with debug-mode assertions only, and a corrupt snapshot must be
    // reported in a Release build too.

    template <typename T>
    hid_t
    file_type();
    template <>
    hid_t
    file_type<double>()
    {
      return H5T_IEEE_F64LE;
    }
    template <>
    hid_t
    file_type<unsigned int>()
    {
      return H5T_STD_U32LE;
    }
    template <typename T>
    hid_t
    memory_type();
    template <>
    hid_t
    memory_type<double>()
    {
      return H5T_NATIVE_DOUBLE;
    }
    template <>
    hid_t
    memory_type<unsigned int>()
    {
      return H5T_NATIVE_UINT;
    }

    /// Closes an HDF5 handle when it goes out of scope.
    class Handle
    {
    public:
      Handle(const hid_t id, herr_t (*close)(hid_t))
          : id(id)
          , close(close)
      {
      }
      ~Handle()
      {
        if (id >= 0)
          close(id);
      }
      Handle(const Handle &) = delete;
      Handle &
      operator=(const Handle &)
        = delete;
      operator hid_t() const
      {
        return id;
      }
      bool
      valid() const
      {
        return id >= 0;
      }

    private:
      hid_t id;
      herr_t (*close)(hid_t);
    };

    class Writer
    {
    public:
      explicit Writer(const std::string &file_name)
          : name(file_name)
          , file(H5Fcreate(file_name.c_str(),
                           H5F_ACC_TRUNC,
                           H5P_DEFAULT,
                           H5P_DEFAULT),
                 H5Fclose)
      {
        check(file.valid(), "cannot create the file");
      }

      void
      group(const std::string &path)
      {
        Handle g(
          H5Gcreate2(file, path.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
          H5Gclose);
        check(g.valid(), "cannot create group " + path);
      }

      template <typename T>
      void
      dataset(const std::string    &path,
              const std::vector<T> &data,
              const unsigned int    columns = 1)
      {
        const hsize_t dims[2] = {data.size() / columns, columns};
        Handle space(H5Screate_simple(columns == 1 ? 1 : 2, dims, nullptr),
                     H5Sclose);
        Handle set(H5Dcreate2(file,
                              path.c_str(),
                              file_type<T>(),
                              space,
                              H5P_DEFAULT,
                              H5P_DEFAULT,
                              H5P_DEFAULT),
                   H5Dclose);
        check(set.valid(), "cannot create dataset " + path);
        if (!data.empty())
          check(
            H5Dwrite(
              set, memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data())
              >= 0,
            "cannot write dataset " + path);
      }

      template <typename T>
      void
      attribute(const std::string &key, const T value)
      {
        Handle space(H5Screate(H5S_SCALAR), H5Sclose);
        Handle a(
          H5Acreate2(
            file, key.c_str(), file_type<T>(), space, H5P_DEFAULT, H5P_DEFAULT),
          H5Aclose);
        check(a.valid() && H5Awrite(a, memory_type<T>(), &value) >= 0,
              "cannot write attribute " + key);
      }

      void
      attribute(const std::string &key, const std::string &value)
      {
        Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
        H5Tset_size(type, value.size() + 1);
        Handle space(H5Screate(H5S_SCALAR), H5Sclose);
        Handle a(
          H5Acreate2(file, key.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
          H5Aclose);
        check(a.valid() && H5Awrite(a, type, value.c_str()) >= 0,
              "cannot write attribute " + key);
      }

      void
      flush()
      {
        check(H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0, "cannot flush");
      }

    private:
      void
      check(const bool ok, const std::string &what) const
      {
        if (!ok)
          throw RunError(name + ": " + what);
      }

      std::string name;
      Handle      file;
    };

    class Reader
    {
    public:
      explicit Reader(const std::string &file_name)
          : name(file_name)
          , file(open(file_name), H5Fclose)
      {
      }

      template <typename T>
      std::vector<T>
      dataset(const std::string &path,
              const std::size_t  rows,
              const unsigned int columns = 1)
      {
        if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0)
          fail("dataset " + path + " is missing");
        Handle set(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
        Handle space(H5Dget_space(set), H5Sclose);
        if (!set.valid() || !space.valid())
          fail("cannot open dataset " + path);
        const int rank    = H5Sget_simple_extent_ndims(space);
        hsize_t   dims[2] = {0, 1};
        if (rank < 1 || rank > 2
            || H5Sget_simple_extent_dims(space, dims, nullptr) < 0
            || dims[0] != rows || (rank == 2 ? dims[1] : 1) != columns)
          fail("dataset " + path + " should have " + std::to_string(rows)
               + " x " + std::to_string(columns) + " entries");
        std::vector<T> data(rows * columns);
        if (!data.empty()
            && H5Dread(set,
                       memory_type<T>(),
                       H5S_ALL,
                       H5S_ALL,
                       H5P_DEFAULT,
                       data.data())
                 < 0)
          fail("cannot read dataset " + path);
        // A snapshot of a run holds finite values only (a run stops at the
        // first one that is not): anything else is a damaged file.
        if constexpr (std::is_floating_point_v<T>)
          for (std::size_t i = 0; i < data.size(); ++i)
            if (!std::isfinite(data[i]))
              fail("dataset " + path + " holds a value that is not finite (row "
                   + std::to_string(i / columns) + ")");
        return data;
      }

      /// The number of rows of dataset @p path.
      std::size_t
      rows(const std::string &path)
      {
        if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0)
          fail("dataset " + path + " is missing");
        Handle  set(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
        Handle  space(H5Dget_space(set), H5Sclose);
        hsize_t dims[2] = {0, 0};
        if (!set.valid() || !space.valid()
            || H5Sget_simple_extent_dims(space, dims, nullptr) < 0)
          fail("cannot read the size of dataset " + path);
        return dims[0];
      }

      template <typename T>
      T
      attribute(const std::string &key)
      {
        T value{};
        if (H5Aexists(file, key.c_str()) <= 0)
          fail("attribute " + key + " is missing");
        Handle a(H5Aopen(file, key.c_str(), H5P_DEFAULT), H5Aclose);
        if (!a.valid() || H5Aread(a, memory_type<T>(), &value) < 0)
          fail("cannot read attribute " + key);
        return value;
      }

      std::string
      string_attribute(const std::string &key)
      {
        if (H5Aexists(file, key.c_str()) <= 0)
          fail("attribute " + key + " is missing");
        Handle a(H5Aopen(file, key.c_str(), H5P_DEFAULT), H5Aclose);
        Handle type(H5Aget_type(a), H5Tclose);
        if (!a.valid() || !type.valid() || H5Tget_class(type) != H5T_STRING)
          fail("attribute " + key + " is not a string");
        std::string value(H5Tget_size(type), '\0');
        if (H5Aread(a, type, value.data()) < 0)
          fail("cannot read attribute " + key);
        value.resize(value.find('\0') == std::string::npos ? value.size()
                                                           : value.find('\0'));
        return value;
      }

      [[noreturn]] void
      fail(const std::string &what) const
      {
        throw InputError(name + ": " + what);
      }

    private:
      static hid_t
      open(const std::string &file_name)
      {
        if (!std::filesystem::exists(file_name))
          throw InputError(file_name + ": no such snapshot file");
        if (H5Fis_hdf5(file_name.c_str()) <= 0)
          throw InputError(file_name + ": not an HDF5 file");
        const hid_t id
          = H5Fopen(file_name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        if (id < 0)
          throw InputError(file_name + ": cannot open the HDF5 file");
        return id;
      }

      std::string name;
      Handle      file;
    };
  } // namespace

  void
  Snapshot::write(const std::string &file_name) const
  {
    // HDF5 prints its own error stack on stderr otherwise; the messages
    // here say what failed.
    const std::lock_guard<std::mutex> lock(hdf5_mutex);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const std::string temporary = file_name + ".part";
    {
      Writer w(temporary);
      w.attribute("format", std::string("hyfrac snapshot"));
      w.attribute("version", format_version);
      w.attribute("time", time);
      w.attribute("step", step);
      w.attribute("frame", frame);
      w.attribute("conversion rule", conversion_rule);

      w.group("/nodes");
      w.dataset("/nodes/reference_position", node_reference_position, 3);
      w.dataset("/nodes/position", node_position, 3);
      w.dataset("/nodes/velocity", node_velocity, 3);
      w.dataset("/nodes/damage", node_damage);
      w.dataset("/nodes/body", node_body);

      w.group("/cells");
      w.dataset("/cells/nodes", cell_nodes, 4);
      w.dataset("/cells/body", cell_body);
      w.dataset("/cells/failed", cell_failed);
      w.dataset("/cells/damage", cell_damage);

      w.group("/particles");
      w.dataset("/particles/origin", particle_origin);
      w.dataset("/particles/body", particle_body);
      w.dataset("/particles/position", particle_position, 3);
      w.dataset("/particles/velocity", particle_velocity, 3);
      w.dataset("/particles/reference_position",
                particle_reference_position,
                3);
      w.dataset("/particles/birth_position", particle_birth_position, 3);
      w.dataset("/particles/birth_frame", particle_birth_frame, 9);
      w.dataset("/particles/birth_time", particle_birth_time);
      w.dataset("/particles/mass", particle_mass);
      w.dataset("/particles/volume", particle_volume);
      w.dataset("/particles/radius", particle_radius);
      w.dataset("/particles/pressure", particle_pressure);
      w.dataset("/particles/damage", particle_damage);

      w.group("/merged");
      w.dataset("/merged/origin", merged_origin);
      w.dataset("/merged/into", merged_into);
      w.flush();
    }
    if (std::rename(temporary.c_str(), file_name.c_str()) != 0)
      throw RunError("cannot rename '" + temporary + "' to '" + file_name
                     + "'");
  }

  Snapshot
  Snapshot::read(const std::string &file_name)
  {
    const std::lock_guard<std::mutex> lock(hdf5_mutex);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    Reader   r(file_name);
    Snapshot s;
    if (r.string_attribute("format") != "hyfrac snapshot")
      r.fail("not a hyfrac snapshot (attribute format)");
    if (const unsigned int v = r.attribute<unsigned int>("version");
        v != format_version)
      r.fail("format version " + std::to_string(v) + ", this hyfrac reads "
             + std::to_string(format_version));
    s.time            = r.attribute<double>("time");
    s.step            = r.attribute<unsigned int>("step");
    s.frame           = r.attribute<unsigned int>("frame");
    s.conversion_rule = r.string_attribute("conversion rule");
    if (s.conversion_rule != "node" && s.conversion_rule != "element"
        && s.conversion_rule != "none")
      r.fail("unknown conversion rule '" + s.conversion_rule + "'");

    const std::size_t n = r.rows("/nodes/body");
    s.node_reference_position
      = r.dataset<double>("/nodes/reference_position", n, 3);
    s.node_position = r.dataset<double>("/nodes/position", n, 3);
    s.node_velocity = r.dataset<double>("/nodes/velocity", n, 3);
    s.node_damage   = r.dataset<double>("/nodes/damage", n);
    s.node_body     = r.dataset<unsigned int>("/nodes/body", n);

    const std::size_t e = r.rows("/cells/body");
    s.cell_nodes        = r.dataset<unsigned int>("/cells/nodes", e, 4);
    s.cell_body         = r.dataset<unsigned int>("/cells/body", e);
    s.cell_failed       = r.dataset<unsigned int>("/cells/failed", e);
    s.cell_damage       = r.dataset<double>("/cells/damage", e);
    if (std::any_of(s.cell_nodes.begin(),
                    s.cell_nodes.end(),
                    [n](const unsigned int v) { return v >= n; }))
      r.fail("dataset /cells/nodes names a node that does not exist");

    const std::size_t p = r.rows("/particles/origin");
    s.particle_origin   = r.dataset<unsigned int>("/particles/origin", p);
    s.particle_body     = r.dataset<unsigned int>("/particles/body", p);
    s.particle_position = r.dataset<double>("/particles/position", p, 3);
    s.particle_velocity = r.dataset<double>("/particles/velocity", p, 3);
    s.particle_reference_position
      = r.dataset<double>("/particles/reference_position", p, 3);
    s.particle_birth_position
      = r.dataset<double>("/particles/birth_position", p, 3);
    s.particle_birth_frame = r.dataset<double>("/particles/birth_frame", p, 9);
    s.particle_birth_time  = r.dataset<double>("/particles/birth_time", p);
    s.particle_mass        = r.dataset<double>("/particles/mass", p);
    s.particle_volume      = r.dataset<double>("/particles/volume", p);
    s.particle_radius      = r.dataset<double>("/particles/radius", p);
    s.particle_pressure    = r.dataset<double>("/particles/pressure", p);
    s.particle_damage      = r.dataset<double>("/particles/damage", p);
    const std::size_t origins_exist = s.conversion_rule == "element" ? e : n;
    if (std::any_of(s.particle_origin.begin(),
                    s.particle_origin.end(),
                    [origins_exist](const unsigned int v)
                    { return v >= origins_exist; }))
      r.fail("dataset /particles/origin names a "
             + std::string(s.conversion_rule == "element" ? "cell" : "node")
             + " that does not exist");

    const std::size_t m = r.rows("/merged/origin");
    s.merged_origin     = r.dataset<unsigned int>("/merged/origin", m);
    s.merged_into       = r.dataset<unsigned int>("/merged/into", m);
    return s;
  }

  double
  Snapshot::read_time(const std::string &file_name)
  {
    const std::lock_guard<std::mutex> lock(hdf5_mutex);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    Reader r(file_name);
    return r.attribute<double>("time");
  }

  std::vector<std::pair<unsigned long, std::string>>
  Snapshot::list(const std::string &directory)
  {
    std::string why;
    const auto  found = numbered_files(directory, "snapshot-", ".h5", &why);
    if (!why.empty())
      throw InputError(directory + ": cannot read the snapshot directory ("
                       + why + ")");
    return found;
  }
} // namespace hyfrac
