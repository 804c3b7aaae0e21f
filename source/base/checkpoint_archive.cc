#include <fstream>
#include <hyfrac/base/checkpoint_archive.h>
#include <hyfrac/base/input_error.h>
#include <sstream>

namespace hyfrac
{
  namespace
  {
    const char magic[8] = {'h', 'y', 'f', 'r', 'a', 'c', 'c', 'k'};

    std::uint64_t
    checksum(const char *data, const std::size_t size)
    {
      std::uint64_t h = 0xcbf29ce484222325ull;
      for (std::size_t i = 0; i < size; ++i)
      {
        h ^= static_cast<unsigned char>(data[i]);
        h *= 0x100000001b3ull;
      }
      return h;
    }

    template <typename T>
    void
    append(std::string &s, const T &value)
    {
      s.append(reinterpret_cast<const char *>(&value), sizeof(T));
    }

    /// The footer: the size of what precedes it and its checksum.
    constexpr std::size_t footer_size = 2 * sizeof(std::uint64_t);

    bool
    verify(const std::string &data, std::string &why)
    {
      if (data.size() < sizeof(magic) + sizeof(std::uint32_t) + footer_size
          || std::memcmp(data.data(), magic, sizeof(magic)) != 0)
      {
        why = "not a hyfrac checkpoint";
        return false;
      }
      std::uint64_t size, sum;
      std::memcpy(&size, data.data() + data.size() - footer_size, 8);
      std::memcpy(&sum, data.data() + data.size() - 8, 8);
      if (size != data.size() - footer_size)
      {
        why = "cut short (written when the run stopped?)";
        return false;
      }
      if (sum != checksum(data.data(), size))
      {
        why = "corrupt (checksum mismatch)";
        return false;
      }
      std::uint32_t version;
      std::memcpy(&version, data.data() + sizeof(magic), sizeof(version));
      if (version != CheckpointWriter::format_version)
      {
        why = "format version " + std::to_string(version) + ", this hyfrac "
              + "reads " + std::to_string(CheckpointWriter::format_version);
        return false;
      }
      return true;
    }

    std::string
    read_all(const std::string &file_name, bool &ok)
    {
      std::ifstream in(file_name, std::ios::binary);
      ok = static_cast<bool>(in);
      std::ostringstream s;
      if (ok)
        s << in.rdbuf();
      return s.str();
    }
  } // namespace

  CheckpointWriter::CheckpointWriter()
  {
    data.append(magic, sizeof(magic));
    append(data, format_version);
  }

  void
  CheckpointWriter::block(const std::string &name,
                          const std::size_t  element_size,
                          const std::size_t  count,
                          const void        *values)
  {
    append(data, static_cast<std::uint32_t>(name.size()));
    data += name;
    append(data, static_cast<std::uint64_t>(element_size));
    append(data, static_cast<std::uint64_t>(count));
    data.append(static_cast<const char *>(values), element_size * count);
  }

  std::string
  CheckpointWriter::contents() const
  {
    std::string out = data;
    append(out, static_cast<std::uint64_t>(data.size()));
    append(out, checksum(data.data(), data.size()));
    return out;
  }

  CheckpointReader::CheckpointReader(const std::string &file_name)
      : file_name(file_name)
  {
    bool ok;
    data = read_all(file_name, ok);
    if (!ok)
      fail("cannot read the checkpoint file");
    std::string why;
    if (!verify(data, why))
      fail(why);
    data.resize(data.size() - footer_size);
    position = sizeof(magic) + sizeof(std::uint32_t);
  }

  bool
  CheckpointReader::is_valid(const std::string &file_name)
  {
    bool              ok;
    const std::string data = read_all(file_name, ok);
    std::string       why;
    return ok && verify(data, why);
  }

  void
  CheckpointReader::fail(const std::string &what) const
  {
    throw InputError(file_name + ": " + what);
  }

  std::string
  CheckpointReader::next_block() const
  {
    std::uint32_t length = 0;
    if (position + sizeof(length) > data.size())
      return "";
    std::memcpy(&length, data.data() + position, sizeof(length));
    if (position + sizeof(length) + length > data.size())
      return "";
    return data.substr(position + sizeof(length), length);
  }

  std::pair<std::size_t, const char *>
  CheckpointReader::block(const std::string &name,
                          const std::size_t  element_size)
  {
    const auto take = [&](const std::size_t n)
    {
      if (position + n > data.size())
        fail("ends inside block '" + name + "'");
      const char *p = data.data() + position;
      position += n;
      return p;
    };
    std::uint32_t length;
    std::memcpy(&length, take(sizeof(length)), sizeof(length));
    const std::string found(take(length), length);
    if (found != name)
      fail("block '" + found + "' where '" + name
           + "' was expected (a checkpoint of another scene or version?)");
    std::uint64_t size, count;
    std::memcpy(&size, take(8), 8);
    std::memcpy(&count, take(8), 8);
    if (size != element_size)
      fail("block '" + name + "' has elements of " + std::to_string(size)
           + " bytes, expected " + std::to_string(element_size));
    return {count, take(size * count)};
  }
} // namespace hyfrac
