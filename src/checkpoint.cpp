#include "checkpoint.hpp"

#include "xxh3_stream.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <regex>
#include <span>
#include <type_traits>

#include "hdf5_handle.hpp"
#include "state_hash.hpp"

namespace silodem {

namespace {

static_assert(sizeof(std::array<double, 2>) == 2 * sizeof(double));
static_assert(sizeof(std::array<ParticleId, 2>) == 2 * sizeof(ParticleId));

/// Applies fn(name, array) to every array of the store, in the file's (and checksum's) order.
template <class Store, class Fn>
void for_each_store_array(Store& s, Fn&& fn) {
  fn("id", s.id);
  fn("frozen", s.frozen);
  fn("x", s.x);
  fn("y", s.y);
  fn("vx", s.vx);
  fn("vy", s.vy);
  fn("omega", s.omega);
  fn("fx", s.fx);
  fn("fy", s.fy);
  fn("torque", s.torque);
  fn("radius", s.radius);
  fn("mass", s.mass);
  fn("inv_mass", s.inv_mass);
  fn("inv_inertia", s.inv_inertia);
  fn("wall_sx", s.wall_sx);
  fn("wall_sy", s.wall_sy);
  fn("floor_sx", s.floor_sx);
  fn("floor_sy", s.floor_sy);
  fn("x_build", s.x_build);
  fn("y_build", s.y_build);
  fn("exited", s.exited);
}

/// HDF5 memory and file types of a stored element type.
template <class T>
struct H5Type;
template <>
struct H5Type<double> {
  static hid_t mem() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
};
template <>
struct H5Type<std::int64_t> {
  static hid_t mem() { return H5T_NATIVE_INT64; }
  static hid_t file() { return H5T_STD_I64LE; }
};
template <>
struct H5Type<std::uint64_t> {
  static hid_t mem() { return H5T_NATIVE_UINT64; }
  static hid_t file() { return H5T_STD_U64LE; }
};
template <>
struct H5Type<std::uint8_t> {
  static hid_t mem() { return H5T_NATIVE_UINT8; }
  static hid_t file() { return H5T_STD_U8LE; }
};

using Hasher = Xxh3Stream;

/// Most specific message of the current HDF5 error stack (then clears the stack).
std::string hdf5_error_text() {
  std::string text;
  auto walk = [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
    auto& s = *static_cast<std::string*>(out);
    if (n == 0 && e->desc) s = e->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk, &text);
  H5Eclear2(H5E_DEFAULT);
  return text.empty() ? std::string("no HDF5 detail") : text;
}

/// Turns HDF5's own error printing off (per thread in a thread-safe HDF5): ours name the file.
void silence_hdf5() {
  H5open();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

[[noreturn]] void refuse(const std::string& path, const std::string& what) {
  throw CheckpointError(fmt::format("checkpoint {}: {}", path, what));
}

bool valid_extra_name(const std::string& n) {
  return !n.empty() && n != "." && n.find('/') == std::string::npos &&
         n.find('\0') == std::string::npos;
}

/// Throws unless every store array has the store's length and the contacts match.
void check_shapes(const std::string& path, const CheckpointData& d) {
  const std::size_t n = d.store.size();
  for_each_store_array(d.store, [&](const char* name, const auto& a) {
    if (a.size() != n)
      refuse(path,
             fmt::format("particle array {} has {} elements, expected {}", name, a.size(), n));
  });
  if (d.history.size() != d.pairs.size())
    refuse(path,
           fmt::format("{} contact histories for {} pairs", d.history.size(), d.pairs.size()));
  auto check_names = [&](const auto& extras) {
    for (const auto& [name, v] : extras)
      if (!valid_extra_name(name)) refuse(path, fmt::format("invalid extra name '{}'", name));
  };
  check_names(d.extra_f64);
  check_names(d.extra_i64);
}

/// Throws unless the ids are nonnegative and distinct (the id -> index map needs both).
void check_ids(const std::string& path, const ParticleStore& s) {
  std::vector<ParticleId> ids(s.id.begin(), s.id.end());
  std::sort(ids.begin(), ids.end());
  if (!ids.empty() && ids.front() < 0)
    refuse(path, fmt::format("negative particle id {}", ids.front()));
  const auto twice = std::adjacent_find(ids.begin(), ids.end());
  if (twice != ids.end()) refuse(path, fmt::format("particle id {} is stored twice", *twice));
}

// --- Writing ------------------------------------------------------------------------------

/// Writes one checkpoint file (not atomically; see write_checkpoint).
class Writer {
 public:
  /// Writes to tmp; messages name the checkpoint `path` it stands for.
  Writer(std::string tmp, std::string path) : tmp_(std::move(tmp)), path_(std::move(path)) {}

  void write(const CheckpointData& d) {
    Hdf5Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    // Newest format: object headers and the superblock carry their own checksums.
    check(fapl && H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST) >= 0,
          "file access properties");
    // No free-space tracking: nothing is ever deleted, and every byte of the file is then read.
    Hdf5Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    check(fcpl && H5Pset_file_space_strategy(fcpl.get(), H5F_FSPACE_STRATEGY_NONE, 0, 1) >= 0,
          "file creation properties");
    Hdf5Handle file(H5Fcreate(tmp_.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose);
    check(file.valid(), "the file");
    write_header(file.get(), d);
    write_particles(file.get(), d.store);
    write_contacts(file.get(), d);
    write_extras(file.get(), d);
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL) >= 0, "the file (flush)");
    check(file.reset(), "the file (close)");
  }

 private:
  void check(bool ok, const std::string& what) const {
    if (!ok) refuse(path_, fmt::format("cannot write {} ({}): {}", what, tmp_, hdf5_error_text()));
  }

  Hdf5Handle group(hid_t loc, const char* name) const {
    // Links kept in the (checksummed) object header, not in a heap with unread free space.
    Hdf5Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
    check(gcpl && H5Pset_link_phase_change(gcpl.get(), 1024, 1000) >= 0,
          "group creation properties");
    Hdf5Handle g(H5Gcreate2(loc, name, H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
    check(g.valid(), fmt::format("group {}", name));
    return g;
  }

  template <class T>
  void attribute(hid_t obj, const char* name, T value) const {
    Hdf5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Hdf5Handle a(H5Acreate2(obj, name, H5Type<T>::file(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                 H5Aclose);
    check(a && H5Awrite(a.get(), H5Type<T>::mem(), &value) >= 0, fmt::format("attribute {}", name));
  }

  /// A rows x cols dataset (1-D when cols == 0).
  template <class T>
  void dataset(hid_t loc, const std::string& name, const T* data, hsize_t rows,
               hsize_t cols = 0) const {
    const hsize_t dims[2] = {rows, cols};
    Hdf5Handle space(H5Screate_simple(cols ? 2 : 1, dims, nullptr), H5Sclose);
    Hdf5Handle d(H5Dcreate2(loc, name.c_str(), H5Type<T>::file(), space.get(), H5P_DEFAULT,
                            H5P_DEFAULT, H5P_DEFAULT),
                 H5Dclose);
    check(d && (rows == 0 ||
                H5Dwrite(d.get(), H5Type<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0),
          fmt::format("dataset {}", name));
  }

  void text(hid_t loc, const char* name, const std::string& s) const {
    // Fixed-length, NUL-padded string of at least one byte (HDF5 has no empty strings).
    Hdf5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    check(type && H5Tset_size(type.get(), std::max<std::size_t>(s.size(), 1)) >= 0 &&
              H5Tset_strpad(type.get(), H5T_STR_NULLPAD) >= 0,
          "string type");
    Hdf5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Hdf5Handle d(
        H5Dcreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        H5Dclose);
    const std::string buf = s.empty() ? std::string(1, '\0') : s;
    check(d && H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) >= 0,
          fmt::format("dataset {}", name));
  }

  void write_header(hid_t file, const CheckpointData& d) const {
    attribute<std::int64_t>(file, "format_version", d.format_version);
    attribute<std::int64_t>(file, "step", d.step);
    attribute<double>(file, "time", d.time);
    attribute<std::uint64_t>(file, "seed", d.seed);
    attribute<std::uint64_t>(file, "config_hash", d.config_hash);
    attribute<std::uint64_t>(file, "state_hash", d.state_hash);
    attribute<std::uint64_t>(file, "checksum", checkpoint_checksum(d));
    text(file, "config_toml", d.config_toml);
  }

  void write_particles(hid_t file, const ParticleStore& s) const {
    const Hdf5Handle g = group(file, "particles");
    attribute<std::int64_t>(g.get(), "count", static_cast<std::int64_t>(s.size()));
    for_each_store_array(
        s, [&](const char* name, const auto& a) { dataset(g.get(), name, a.data(), a.size()); });
  }

  void write_contacts(hid_t file, const CheckpointData& d) const {
    const Hdf5Handle g = group(file, "contacts");
    dataset(g.get(), "pairs", reinterpret_cast<const ParticleId*>(d.pairs.data()), d.pairs.size(),
            2);
    dataset(g.get(), "history", reinterpret_cast<const double*>(d.history.data()), d.history.size(),
            2);
  }

  void write_extras(hid_t file, const CheckpointData& d) const {
    const Hdf5Handle g = group(file, "extra");
    const Hdf5Handle f = group(g.get(), "f64");
    for (const auto& [name, v] : d.extra_f64) dataset(f.get(), name, v.data(), v.size());
    const Hdf5Handle i = group(g.get(), "i64");
    for (const auto& [name, v] : d.extra_i64) dataset(i.get(), name, v.data(), v.size());
  }

  std::string tmp_, path_;
};

/// Flushes a closed file (or a folder's entries) to the disk; messages name the checkpoint.
void fsync_path(const std::string& target, const std::string& checkpoint, bool directory) {
  const int fd = ::open(target.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0)
    refuse(checkpoint, fmt::format("cannot open {} for fsync: {}", target, std::strerror(errno)));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // Some file systems cannot fsync a folder (EINVAL); the rename is then as durable as it gets.
  if (rc != 0 && !(directory && err == EINVAL))
    refuse(checkpoint, fmt::format("fsync of {} failed: {}", target, std::strerror(err)));
}

std::string parent_folder(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

// --- Reading ------------------------------------------------------------------------------

/// Reads one checkpoint file; every fault is refused with a message naming the file.
class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  CheckpointData read() {
    open();
    CheckpointData d;
    d.source = path_;
    read_header(d);
    read_particles(d.store);
    read_contacts(d);
    read_extras(d);
    const std::uint64_t computed = checkpoint_checksum(d);
    if (computed != stored_checksum_)
      fail(fmt::format("checksum mismatch (stored {}, computed {})", hash_hex(stored_checksum_),
                       hash_hex(computed)));
    return d;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { refuse(path_, what); }

  void open() {
    const int fd = ::open(path_.c_str(), O_RDONLY);
    if (fd < 0) fail(fmt::format("cannot open: {}", std::strerror(errno)));
    struct stat st {};
    const int rc = ::fstat(fd, &st);
    ::close(fd);
    if (rc != 0) fail(fmt::format("cannot stat: {}", std::strerror(errno)));
    file_size_ = static_cast<std::uint64_t>(st.st_size);
    if (H5Fis_hdf5(path_.c_str()) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      fail(fmt::format("not an HDF5 file ({} bytes)", file_size_));
    }
    file_ = Hdf5Handle(H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file_) {
      const std::string why = hdf5_error_text();
      if (why.find("truncated") != std::string::npos)
        fail(fmt::format("truncated ({} bytes on disk; HDF5: {})", file_size_, why));
      fail(fmt::format("damaged: HDF5 cannot open it ({})", why));
    }
  }

  /// True if loc has the link; an HDF5 failure (damaged metadata) is refused as such.
  bool has_link(hid_t loc, const std::string& name, const std::string& full) const {
    const htri_t r = H5Lexists(loc, name.c_str(), H5P_DEFAULT);
    if (r < 0) fail(fmt::format("cannot look up {}: {}", full, hdf5_error_text()));
    return r > 0;
  }

  Hdf5Handle group(hid_t loc, const std::string& name, const std::string& full) const {
    if (!has_link(loc, name, full)) fail("missing group " + full);
    Hdf5Handle g(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), H5Gclose);
    if (!g) fail(fmt::format("cannot open group {}: {}", full, hdf5_error_text()));
    return g;
  }

  /// True if the stored type has the class, size and sign of T.
  template <class T>
  static bool same_type(hid_t type) {
    const H5T_class_t c = H5Tget_class(type);
    if (H5Tget_size(type) != sizeof(T)) return false;
    if constexpr (std::is_floating_point_v<T>)
      return c == H5T_FLOAT;
    else
      return c == H5T_INTEGER &&
             H5Tget_sign(type) == (std::is_signed_v<T> ? H5T_SGN_2 : H5T_SGN_NONE);
  }

  template <class T>
  T attribute(hid_t obj, const char* name, const std::string& owner) const {
    const htri_t exists = H5Aexists(obj, name);
    if (exists < 0)
      fail(fmt::format("cannot look up attribute {}{}: {}", owner, name, hdf5_error_text()));
    if (exists == 0) fail(fmt::format("missing attribute {}{}", owner, name));
    Hdf5Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
    Hdf5Handle type(a ? H5Aget_type(a.get()) : H5I_INVALID_HID, H5Tclose);
    if (!type || !same_type<T>(type.get()))
      fail(fmt::format("attribute {}{} has the wrong type", owner, name));
    T v{};
    if (H5Aread(a.get(), H5Type<T>::mem(), &v) < 0)
      fail(fmt::format("cannot read attribute {}{}: {}", owner, name, hdf5_error_text()));
    return v;
  }

  /// A dataset of `rows` x cols elements (cols == 0: 1-D; rows < 0: any number of rows).
  template <class T>
  std::vector<T> dataset(hid_t loc, const std::string& name, const std::string& full,
                         std::int64_t rows, hsize_t cols = 0) const {
    if (!has_link(loc, name, full)) fail("missing dataset " + full);
    Hdf5Handle d(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d) fail(fmt::format("cannot open dataset {}: {}", full, hdf5_error_text()));
    Hdf5Handle type(H5Dget_type(d.get()), H5Tclose);
    if (!type || !same_type<T>(type.get()))
      fail(fmt::format("dataset {} has the wrong type", full));
    const hsize_t n = checked_rows(d.get(), full, rows, cols);
    const hsize_t elements = n * std::max<hsize_t>(cols, 1);
    if (elements * sizeof(T) > file_size_)
      fail(fmt::format("dataset {} has {} elements, more than the file holds", full, elements));
    std::vector<T> v(elements);
    if (elements && H5Dread(d.get(), H5Type<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      fail(fmt::format("cannot read dataset {}: {}", full, hdf5_error_text()));
    return v;
  }

  /// Number of rows of a dataset, checked against the expected shape.
  hsize_t checked_rows(hid_t d, const std::string& full, std::int64_t rows, hsize_t cols) const {
    Hdf5Handle space(H5Dget_space(d), H5Sclose);
    const int rank = space ? H5Sget_simple_extent_ndims(space.get()) : -1;
    hsize_t dims[2] = {0, 0};
    if (rank != (cols ? 2 : 1) || H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0 ||
        (cols && dims[1] != cols))
      fail(fmt::format("dataset {} has rank {}, expected {}", full, rank,
                       cols ? fmt::format("2 (rows x {})", cols) : std::string("1")));
    if (rows >= 0 && dims[0] != static_cast<hsize_t>(rows))
      fail(fmt::format("dataset {} has {} elements, expected {}", full, dims[0], rows));
    return dims[0];
  }

  std::string text(hid_t loc, const char* name) const {
    if (!has_link(loc, name, fmt::format("/{}", name)))
      fail(fmt::format("missing dataset /{}", name));
    Hdf5Handle d(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose);
    Hdf5Handle type(d ? H5Dget_type(d.get()) : H5I_INVALID_HID, H5Tclose);
    if (!type || H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) != 0)
      fail(fmt::format("dataset /{} is not a fixed-length string", name));
    const std::size_t size = H5Tget_size(type.get());
    if (size > file_size_) fail(fmt::format("dataset /{} is larger than the file", name));
    std::string s(size, '\0');
    if (H5Dread(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, s.data()) < 0)
      fail(fmt::format("cannot read dataset /{}: {}", name, hdf5_error_text()));
    s.resize(std::strlen(s.c_str()));
    return s;
  }

  void read_header(CheckpointData& d) {
    const hid_t f = file_.get();
    const auto version = attribute<std::int64_t>(f, "format_version", "/");
    if (version != kCheckpointFormatVersion)
      fail(fmt::format("format version {} not supported (supported: {})", version,
                       kCheckpointFormatVersion));
    d.format_version = static_cast<int>(version);
    d.step = attribute<std::int64_t>(f, "step", "/");
    d.time = attribute<double>(f, "time", "/");
    d.seed = attribute<std::uint64_t>(f, "seed", "/");
    d.config_hash = attribute<std::uint64_t>(f, "config_hash", "/");
    d.state_hash = attribute<std::uint64_t>(f, "state_hash", "/");
    stored_checksum_ = attribute<std::uint64_t>(f, "checksum", "/");
    d.config_toml = text(f, "config_toml");
  }

  void read_particles(ParticleStore& s) const {
    const Hdf5Handle g = group(file_.get(), "particles", "/particles");
    const auto count = attribute<std::int64_t>(g.get(), "count", "/particles/");
    if (count < 0) fail(fmt::format("attribute /particles/count is negative ({})", count));
    for_each_store_array(s, [&](const char* name, auto& a) {
      using T = typename std::remove_reference_t<decltype(a)>::value_type;
      // Into the store's own arrays (each keeps its placement, staggered_allocator.hpp).
      const std::vector<T> v = dataset<T>(g.get(), name, fmt::format("/particles/{}", name), count);
      a.assign(v.begin(), v.end());
    });
  }

  void read_contacts(CheckpointData& d) const {
    const Hdf5Handle g = group(file_.get(), "contacts", "/contacts");
    const auto ids = dataset<ParticleId>(g.get(), "pairs", "/contacts/pairs", -1, 2);
    const auto rows = static_cast<std::int64_t>(ids.size() / 2);
    const auto s = dataset<double>(g.get(), "history", "/contacts/history", rows, 2);
    d.pairs.resize(static_cast<std::size_t>(rows));
    d.history.resize(static_cast<std::size_t>(rows));
    std::memcpy(d.pairs.data(), ids.data(), ids.size() * sizeof(ParticleId));
    std::memcpy(d.history.data(), s.data(), s.size() * sizeof(double));
  }

  template <class T>
  void read_extra_group(hid_t extra, const char* kind,
                        std::map<std::string, std::vector<T>>& out) const {
    const Hdf5Handle g = group(extra, kind, fmt::format("/extra/{}", kind));
    H5G_info_t info{};
    if (H5Gget_info(g.get(), &info) < 0)
      fail(fmt::format("cannot list /extra/{}: {}", kind, hdf5_error_text()));
    for (hsize_t k = 0; k < info.nlinks; ++k) {
      const std::string name = link_name(g.get(), k, kind);
      out[name] = dataset<T>(g.get(), name, fmt::format("/extra/{}/{}", kind, name), -1);
    }
  }

  std::string link_name(hid_t g, hsize_t k, const char* kind) const {
    const ssize_t len =
        H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
    if (len <= 0 || static_cast<std::uint64_t>(len) > file_size_)
      fail(fmt::format("cannot list /extra/{}: {}", kind, hdf5_error_text()));
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size(),
                       H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(len));
    return name;
  }

  void read_extras(CheckpointData& d) const {
    const Hdf5Handle g = group(file_.get(), "extra", "/extra");
    read_extra_group(g.get(), "f64", d.extra_f64);
    read_extra_group(g.get(), "i64", d.extra_i64);
  }

  std::string path_;
  Hdf5Handle file_;
  std::uint64_t file_size_ = 0;
  std::uint64_t stored_checksum_ = 0;
};

/// Step of a checkpoint file name, or -1 if the name is not one.
Step checkpoint_step(const std::string& name) {
  static const std::regex pattern(R"(checkpoint-([0-9]{12,18})\.h5)");
  std::smatch m;
  if (!std::regex_match(name, m, pattern)) return -1;
  return std::stoll(m[1].str());
}

}  // namespace

std::uint64_t checkpoint_checksum(const CheckpointData& d) {
  Hasher h;
  h.text("silodem checkpoint");
  h.value(static_cast<std::int64_t>(d.format_version));
  h.value(d.step);
  h.value(d.time);
  h.value(d.seed);
  h.value(d.config_hash);
  h.value(d.state_hash);
  h.text(d.config_toml);
  h.value(static_cast<std::uint64_t>(d.store.size()));
  for_each_store_array(d.store, [&](const char*, const auto& a) { h.array(a); });
  h.value(static_cast<std::uint64_t>(d.pairs.size()));
  h.bytes(d.pairs.data(), d.pairs.size() * sizeof(d.pairs[0]));
  h.value(static_cast<std::uint64_t>(d.history.size()));
  h.bytes(d.history.data(), d.history.size() * sizeof(d.history[0]));
  auto extras = [&h](const auto& m) {
    h.value(static_cast<std::uint64_t>(m.size()));
    for (const auto& [name, v] : m) {
      h.text(name);
      h.array(v);
    }
  };
  extras(d.extra_f64);
  extras(d.extra_i64);
  return h.digest();
}

CheckpointData capture_checkpoint(const Simulation& sim, std::uint64_t seed,
                                  std::uint64_t config_hash, const std::string& config_toml) {
  CheckpointData d;
  d.step = sim.step_count();
  d.time = sim.time();
  d.seed = seed;
  d.config_hash = config_hash;
  d.config_toml = config_toml;
  d.store = sim.store();
  const NeighborList& list = sim.list();
  const ParticleStore& s = sim.store();
  // Every history whose bits are not +0 (a -0 is kept too, so the restart is bitwise).
  for (std::size_t row = 0; row < list.num_rows(); ++row)
    for (Index k = list.row_begin[row]; k < list.row_begin[row + 1]; ++k) {
      if (std::bit_cast<std::uint64_t>(list.hist_x[k]) == 0 &&
          std::bit_cast<std::uint64_t>(list.hist_y[k]) == 0)
        continue;
      d.pairs.push_back({s.id[list.owner[row]], s.id[list.partner[k]]});
      d.history.push_back({list.hist_x[k], list.hist_y[k]});
    }
  d.state_hash = state_hash(s, list, sim.step_count());
  return d;
}

void restore_checkpoint(Simulation& sim, const CheckpointData& d) {
  const std::string where = d.source.empty() ? std::string("(in memory)") : d.source;
  check_shapes(where, d);
  check_ids(where, d.store);
  // A fresh engine on the saved store (the grid follows from params and radii, as at the start).
  Simulation fresh(sim.params(), d.store);
  try {
    fresh.restore(d.step, d.pairs, d.history);
  } catch (const std::runtime_error& e) {
    refuse(where, e.what());
  }
  const std::uint64_t h = state_hash(fresh.store(), fresh.list(), fresh.step_count());
  if (h != d.state_hash)
    refuse(where, fmt::format("state hash after restore is {}, the checkpoint saved {} "
                              "(different simulation parameters or build?)",
                              hash_hex(h), hash_hex(d.state_hash)));
  sim = std::move(fresh);
}

void write_checkpoint(const std::string& path, const CheckpointData& d) {
  silence_hdf5();
  check_shapes(path, d);
  const std::string tmp = path + ".tmp";
  try {
    Writer(tmp, path).write(d);
    fsync_path(tmp, path, false);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    refuse(path, fmt::format("cannot rename {} to it: {}", tmp, std::strerror(err)));
  }
  fsync_path(parent_folder(path), path, true);
}

CheckpointData read_checkpoint(const std::string& path) {
  silence_hdf5();
  return Reader(path).read();
}

std::string checkpoint_path(const std::string& dir, Step step) {
  return (std::filesystem::path(dir) / fmt::format("checkpoint-{:012d}.h5", step)).string();
}

std::vector<std::string> list_checkpoints(const std::string& dir) {
  std::vector<std::pair<Step, std::string>> found;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const Step step = checkpoint_step(e.path().filename().string());
    if (step >= 0 && e.is_regular_file(ec)) found.emplace_back(step, e.path().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> paths;
  for (auto& [step, p] : found) paths.push_back(std::move(p));
  return paths;
}

std::optional<std::pair<std::string, CheckpointData>> newest_valid_checkpoint(
    const std::string& dir, std::vector<std::string>* refused) {
  const std::vector<std::string> paths = list_checkpoints(dir);
  for (auto it = paths.rbegin(); it != paths.rend(); ++it) {
    try {
      return std::make_pair(*it, read_checkpoint(*it));
    } catch (const CheckpointError& e) {
      if (refused) refused->push_back(e.what());
    }
  }
  return std::nullopt;
}

}  // namespace silodem
