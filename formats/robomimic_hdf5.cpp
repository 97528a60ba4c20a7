#include "formats/robomimic_hdf5.hpp"

#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>
#if defined(BCSTATION_SANITIZE)
#include <fcntl.h>
#include <sanitizer/common_interface_defs.h>
#endif

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <thread>
#include <utility>

namespace bc::formats {
namespace {

/// Owns one hid_t and closes it with its own H5*close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  ~Handle() { Reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      Reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      close_ = o.close_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  void Reset() {
    if (id_ >= 0 && close_ != nullptr) close_(id_);
    id_ = H5I_INVALID_HID;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

/// Throws FormatError "<file>: <what>" unless `id` is valid; else owns it.
Handle Own(hid_t id, Handle::Closer close, const std::string& file, const std::string& what) {
  if (id < 0) throw FormatError(file + ": HDF5 could not " + what);
  return Handle(id, close);
}

void Ok(herr_t status, const std::string& file, const std::string& what) {
  if (status < 0) throw FormatError(file + ": HDF5 could not " + what);
}

Handle Space(const std::vector<hsize_t>& dims, const std::string& file) {
  if (dims.empty()) return Own(H5Screate(H5S_SCALAR), H5Sclose, file, "make a dataspace");
  return Own(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, file,
             "make a dataspace");
}

Handle VlenString(const std::string& file) {
  Handle t = Own(H5Tcopy(H5T_C_S1), H5Tclose, file, "make a string type");
  Ok(H5Tset_size(t.get(), H5T_VARIABLE), file, "make a string type");
  Ok(H5Tset_cset(t.get(), H5T_CSET_UTF8), file, "make a string type");
  return t;
}

void WriteAttr(hid_t obj, const std::string& name, const nlohmann::json& v,
               const std::string& file) {
  const std::string what = "write attribute " + name;
  Handle space = Space({}, file);
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    Handle type = VlenString(file);
    Handle a = Own(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                   H5Aclose, file, what);
    const char* p = s.c_str();
    Ok(H5Awrite(a.get(), type.get(), &p), file, what);
  } else if (v.is_number_unsigned()) {
    const std::uint64_t x = v.get<std::uint64_t>();
    Handle a =
        Own(H5Acreate2(obj, name.c_str(), H5T_STD_U64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
            H5Aclose, file, what);
    Ok(H5Awrite(a.get(), H5T_NATIVE_UINT64, &x), file, what);
  } else if (v.is_number_integer() || v.is_boolean()) {
    const std::int64_t x = v.is_boolean() ? std::int64_t{v.get<bool>()} : v.get<std::int64_t>();
    Handle a =
        Own(H5Acreate2(obj, name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
            H5Aclose, file, what);
    Ok(H5Awrite(a.get(), H5T_NATIVE_INT64, &x), file, what);
  } else if (v.is_number_float()) {
    const double x = v.get<double>();
    Handle a =
        Own(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
            H5Aclose, file, what);
    Ok(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &x), file, what);
  } else {
    throw FormatError(file + ": attribute " + name + " is neither a string nor a number");
  }
}

Handle Group(hid_t parent, const std::string& name, const std::string& file) {
  return Own(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
             file, "create group " + name);
}

/// A new dataset; `chunk` non-empty makes it chunked with shuffle + gzip.
Handle Dataset(hid_t parent, const std::string& name, hid_t file_type,
               const std::vector<hsize_t>& dims, const std::vector<hsize_t>& chunk, int gzip,
               const std::string& file) {
  const std::string what = "create dataset " + name;
  Handle space = Space(dims, file);
  Handle dcpl = Own(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, file, what);
  if (!chunk.empty()) {
    Ok(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), file, what);
    Ok(H5Pset_shuffle(dcpl.get()), file, what);
    Ok(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(gzip)), file, what);
  }
  return Own(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(),
                        H5P_DEFAULT),
             H5Dclose, file, what);
}

/// The file and memory dataspaces of rows [first, first + rows) of `ds`
/// (all of its other dimensions).
std::pair<Handle, Handle> RowSpaces(hid_t ds, hsize_t first, hsize_t rows, const std::string& file,
                                    const std::string& what) {
  Handle fspace = Own(H5Dget_space(ds), H5Sclose, file, what);
  const int rank = H5Sget_simple_extent_ndims(fspace.get());
  if (rank < 1) throw FormatError(file + ": HDF5 could not " + what);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(fspace.get(), dims.data(), nullptr);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = first;
  count[0] = rows;
  Ok(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                         nullptr),
     file, what);
  Handle mspace = Space(count, file);
  return {std::move(fspace), std::move(mspace)};
}

/// Writes `rows` rows at row `first` of `ds`.
void WriteRows(hid_t ds, hid_t mem_type, hsize_t first, hsize_t rows, const void* data,
               const std::string& file, const std::string& what) {
  const auto [fspace, mspace] = RowSpaces(ds, first, rows, file, what);
  Ok(H5Dwrite(ds, mem_type, mspace.get(), fspace.get(), H5P_DEFAULT, data), file, what);
}

/// Reads rows [first, first + rows) of `ds`.
void ReadRows(hid_t ds, hid_t mem_type, hsize_t first, hsize_t rows, void* out,
              const std::string& file, const std::string& what) {
  const auto [fspace, mspace] = RowSpaces(ds, first, rows, file, what);
  Ok(H5Dread(ds, mem_type, mspace.get(), fspace.get(), H5P_DEFAULT, out), file, what);
}

/// next_obs frames from obs's stored chunks: chunk t of next_obs is chunk
/// min(t+1, T-1) of obs, already shuffled and compressed, so each frame is
/// compressed once (H5Dread_chunk / H5Dwrite_chunk; the filters are the same).
/// False when the library refuses, and the caller writes the frames instead.
bool CopyShiftedChunks(hid_t src, hid_t dst, hsize_t t) {
  if (H5Dflush(src) < 0) return false;
  std::vector<unsigned char> buf;
  for (hsize_t i = 0; i < t; ++i) {
    const hsize_t from[4] = {std::min(i + 1, t - 1), 0, 0, 0};
    const hsize_t to[4] = {i, 0, 0, 0};
    hsize_t size = 0;
    if (H5Dget_chunk_storage_size(src, from, &size) < 0 || size == 0) return false;
    buf.resize(size);
    std::uint32_t filters = 0;
    if (H5Dread_chunk(src, H5P_DEFAULT, from, &filters, buf.data()) < 0) return false;
    if (H5Dwrite_chunk(dst, H5P_DEFAULT, filters, to, size, buf.data()) < 0) return false;
  }
  return true;
}

/// obs (shift 0) or next_obs (shift 1: rows 1..T-1, then the last again).
/// With `obs_images`, next_obs's frames are copied from its chunks. Returns
/// the image dataset.
Handle WriteObs(hid_t group, const RobomimicDemo& d, int shift, int gzip, const std::string& file,
                hid_t obs_images = H5I_INVALID_HID) {
  const hsize_t t = d.frames.size();
  const hsize_t head = t - static_cast<hsize_t>(shift);
  const std::string what = "write " + d.name + (shift ? "/next_obs" : "/obs");
  Handle images = Dataset(group, "wrist_rgb", H5T_STD_U8LE, {t, kFrameSide, kFrameSide, 3},
                          {1, kFrameSide, kFrameSide, 3}, gzip, file);
  if (!(shift && obs_images >= 0 && CopyShiftedChunks(obs_images, images.get(), t))) {
    if (head > 0) {
      WriteRows(images.get(), H5T_NATIVE_UINT8, 0, head, d.frames[shift].rgb.data(), file, what);
    }
    if (shift) {
      WriteRows(images.get(), H5T_NATIVE_UINT8, t - 1, 1, d.frames.back().rgb.data(), file, what);
    }
  }
  Handle ds = Dataset(group, "joint_pos", H5T_IEEE_F64LE, {t, kJointCount}, {}, gzip, file);
  if (head > 0) WriteRows(ds.get(), H5T_NATIVE_DOUBLE, 0, head, d.joints[shift].data(), file, what);
  if (shift) WriteRows(ds.get(), H5T_NATIVE_DOUBLE, t - 1, 1, d.joints.back().data(), file, what);
  return images;
}

bool Exists(hid_t parent, const std::string& path) {
  // Each component must exist for H5Lexists not to fail. Only hard links
  // count: a soft link may loop and an external link opens another file.
  std::size_t pos = 0;
  while (true) {
    const std::size_t slash = path.find('/', pos);
    const std::string prefix = path.substr(0, slash);
    if (H5Lexists(parent, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    H5L_info_t link;
    if (H5Lget_info(parent, prefix.c_str(), &link, H5P_DEFAULT) < 0 || link.type != H5L_TYPE_HARD) {
      return false;
    }
    if (slash == std::string::npos) return true;
    pos = slash + 1;
  }
}

H5I_type_t KindOf(hid_t parent, const std::string& path) {
  if (!Exists(parent, path)) return H5I_BADID;
  const Handle o(H5Oopen(parent, path.c_str(), H5P_DEFAULT), H5Oclose);
  return o ? H5Iget_type(o.get()) : H5I_BADID;
}

std::vector<std::string> Children(hid_t group, const std::string& file) {
  H5G_info_t info;
  Ok(H5Gget_info(group, &info), file, "list a group");
  if (info.nlinks > kMaxGroupLinks) {
    throw FormatError(file + ": a group holds " + std::to_string(info.nlinks) + " links, at most " +
                      std::to_string(kMaxGroupLinks));
  }
  std::vector<std::string> out;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t n =
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (n < 0) throw FormatError(file + ": HDF5 could not list a group");
    if (static_cast<std::size_t>(n) > kMaxNameBytes) {
      throw FormatError(file + ": a link name of " + std::to_string(n) + " bytes, at most " +
                        std::to_string(kMaxNameBytes));
    }
    std::string name(static_cast<std::size_t>(n) + 1, '\0');
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(),
                       H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(n));
    out.push_back(name);
  }
  return out;
}

std::string DtypeName(hid_t type) {
  const H5T_class_t c = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  if (c == H5T_INTEGER) {
    return std::string(H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") +
           std::to_string(size * 8);
  }
  if (c == H5T_FLOAT) return "float" + std::to_string(size * 8);
  if (c == H5T_STRING) return H5Tis_variable_str(type) > 0 ? "object" : "|S" + std::to_string(size);
  if (c == H5T_ENUM) return "enum";
  if (c == H5T_COMPOUND) return "compound";
  return "other";
}

struct DatasetShape {
  std::vector<hsize_t> dims;
  H5T_class_t cls = H5T_NO_CLASS;
  std::size_t size = 0;
  bool is_signed = false;
  std::string dtype;
};

DatasetShape ShapeOf(hid_t parent, const std::string& path, const std::string& file) {
  Handle ds = Own(H5Dopen2(parent, path.c_str(), H5P_DEFAULT), H5Dclose, file, "open " + path);
  Handle space = Own(H5Dget_space(ds.get()), H5Sclose, file, "read the shape of " + path);
  Handle type = Own(H5Dget_type(ds.get()), H5Tclose, file, "read the type of " + path);
  DatasetShape s;
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) throw FormatError(file + ": HDF5 could not read the shape of " + path);
  s.dims.resize(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), s.dims.data(), nullptr);
  s.cls = H5Tget_class(type.get());
  s.size = H5Tget_size(type.get());
  s.is_signed = s.cls == H5T_INTEGER && H5Tget_sign(type.get()) != H5T_SGN_NONE;
  s.dtype = DtypeName(type.get());
  return s;
}

/// HDF5's deflate filter doubles its output buffer until the stream ends,
/// so a chunk of a few KB may inflate to gigabytes (and HDF5 will not let
/// its predefined filters be replaced). Before HDF5 reads a gzip chunk, it
/// is inflated here through a fixed 64 KB window, counting: a chunk that
/// inflates past `limit` bytes is refused. `raw` is the stored chunk.
bool InflatesWithin(const std::vector<std::uint8_t>& raw, std::size_t size, std::uint64_t limit) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return false;
  std::vector<Bytef> window(64 * 1024);
  z.next_in = const_cast<Bytef*>(raw.data());
  z.avail_in = static_cast<uInt>(size);
  int status = Z_OK;
  while (status == Z_OK && z.total_out <= limit) {
    z.next_out = window.data();
    z.avail_out = static_cast<uInt>(window.size());
    status = inflate(&z, Z_NO_FLUSH);
    if (status == Z_BUF_ERROR) break;  // the stream is cut short
  }
  const bool ok = status == Z_STREAM_END && z.total_out <= limit;
  inflateEnd(&z);
  return ok;
}

/// Refuses a chunked, gzip-filtered dataset one of whose chunks is stored
/// larger than it could be or inflates past its size: every chunk read raw
/// (at most a chunk's bytes plus slack) and inflated as InflatesWithin does.
/// The caller has refused any order but h5py's (shuffle, gzip, fletcher32);
/// `deflate_at` is gzip's place in the pipeline, whose bit in a chunk's
/// filter mask says gzip was skipped for it (it did not compress).
void CheckGzipChunks(hid_t ds, const std::vector<hsize_t>& dims, const std::vector<hsize_t>& chunk,
                     std::uint64_t chunk_bytes, int deflate_at, bool fletcher_after,
                     const std::string& file, const std::string& name) {
  const std::uint64_t max_stored = chunk_bytes + chunk_bytes / 64 + 1024 + (fletcher_after ? 4 : 0);
  std::vector<hsize_t> at(dims.size(), 0);
  std::vector<std::uint8_t> raw;
  while (true) {
    unsigned mask = 0;
    haddr_t addr = 0;
    hsize_t size = 0;
    Ok(H5Dget_chunk_info_by_coord(ds, at.data(), &mask, &addr, &size), file,
       "read the chunks of " + name);
    if (size > max_stored) {
      throw FormatError(file + ": " + name + " stores a chunk of " + std::to_string(size) +
                        " bytes, more than a " + std::to_string(chunk_bytes) + "-byte chunk needs");
    }
    if ((mask & (1u << deflate_at)) == 0) {
      raw.resize(std::max<std::size_t>(size, 1));
      std::uint32_t filters = 0;
      Ok(H5Dread_chunk(ds, H5P_DEFAULT, at.data(), &filters, raw.data()), file, "read " + name);
      if (!InflatesWithin(raw, size - (fletcher_after && size >= 4 ? 4 : 0), chunk_bytes)) {
        throw FormatError(file + ": " + name + " holds a gzip chunk that does not inflate to " +
                          std::to_string(chunk_bytes) +
                          " bytes (damaged, or a decompression bomb)");
      }
    }
    std::size_t i = dims.size();
    while (i > 0) {  // the next chunk's coordinates, last dimension fastest
      --i;
      at[i] += chunk[i];
      if (at[i] < dims[i]) break;
      at[i] = 0;
      if (i == 0) return;
    }
  }
}

/// Refuses a dataset that does not hold what it declares: sizes multiplied
/// in 64 bits with overflow checks, external and virtual storage refused,
/// chunks over kMaxChunkBytes refused, and every chunk (or the contiguous
/// block) of a non-empty dataset written: an unwritten chunk reads as fill
/// values, not as data. Returns the chunk's bytes (0 when not chunked).
std::uint64_t CheckHeld(hid_t ds, const DatasetShape& s, const std::string& file,
                        const std::string& name) {
  const auto fail = [&](const std::string& what) { throw FormatError(file + ": " + name + what); };
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t values = 1;
  for (const hsize_t d : s.dims) {
    if (d != 0 && values > kMax / d) fail(" declares more than 2^64 values");
    values *= d;
  }
  if (s.size == 0 || values > kMax / s.size) fail(" declares more than 2^64 bytes");
  Handle dcpl = Own(H5Dget_create_plist(ds), H5Pclose, file, "read the layout of " + name);
  if (H5Pget_external_count(dcpl.get()) != 0) fail(" is stored in external files (refused)");
  // Only filters whose output is bounded by the chunk: gzip (checked chunk
  // by chunk below), shuffle and fletcher32; szip, for one, allocates what
  // its header says.
  const int filters = H5Pget_nfilters(dcpl.get());
  int deflate_at = -1;
  bool shuffle_after = false, fletcher_after = false;
  for (int i = 0; i < filters; ++i) {
    unsigned flags = 0;
    std::size_t n = 0;
    const H5Z_filter_t id = H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags, &n,
                                           nullptr, 0, nullptr, nullptr);
    if (id != H5Z_FILTER_DEFLATE && id != H5Z_FILTER_SHUFFLE && id != H5Z_FILTER_FLETCHER32) {
      fail(" uses HDF5 filter " + std::to_string(id) +
           " (only gzip, shuffle and fletcher32 are read)");
    }
    if (id == H5Z_FILTER_DEFLATE) {
      if (deflate_at >= 0) fail(" applies gzip twice (refused)");
      deflate_at = i;
    } else if (deflate_at >= 0) {
      (id == H5Z_FILTER_SHUFFLE ? shuffle_after : fletcher_after) = true;
    }
  }
  if (shuffle_after) fail(" shuffles after gzip (refused: h5py shuffles before)");
  const int rank = static_cast<int>(s.dims.size());
  switch (H5Pget_layout(dcpl.get())) {
    case H5D_COMPACT:  // in the object header: held
      return 0;
    case H5D_CONTIGUOUS:
      if (values > 0 && H5Dget_storage_size(ds) < values * s.size) {
        fail(" declares " + std::to_string(values * s.size) + " bytes but the file holds " +
             std::to_string(H5Dget_storage_size(ds)) + " of them (never written)");
      }
      return 0;
    case H5D_CHUNKED: {
      std::vector<hsize_t> chunk(s.dims.size(), 0);
      if (rank == 0 || H5Pget_chunk(dcpl.get(), rank, chunk.data()) != rank) {
        fail(": HDF5 could not read its chunk shape");
      }
      std::uint64_t chunk_bytes = s.size, chunks = 1;
      for (std::size_t i = 0; i < chunk.size(); ++i) {
        if (chunk[i] == 0 || chunk_bytes > kMaxChunkBytes / chunk[i]) {
          fail(" has chunks over " + std::to_string(kMaxChunkBytes) + " bytes");
        }
        chunk_bytes *= chunk[i];
        const std::uint64_t along = s.dims[i] / chunk[i] + (s.dims[i] % chunk[i] != 0);
        if (along != 0 && chunks > kMax / along) fail(" declares more than 2^64 chunks");
        chunks *= along;
      }
      if (chunk_bytes > kMaxChunkBytes) {
        fail(" has chunks of " + std::to_string(chunk_bytes) + " bytes, at most " +
             std::to_string(kMaxChunkBytes));
      }
      Handle space = Own(H5Dget_space(ds), H5Sclose, file, "read the shape of " + name);
      hsize_t written = 0;
      Ok(H5Dget_num_chunks(ds, space.get(), &written), file, "count the chunks of " + name);
      if (written < chunks) {
        fail(" declares " + std::to_string(s.dims.empty() ? 0 : s.dims[0]) + " steps but " +
             std::to_string(chunks - written) + " of its " + std::to_string(chunks) +
             " chunks were never written");
      }
      if (chunks > kMaxChunks) {
        fail(" has " + std::to_string(chunks) + " chunks, at most " + std::to_string(kMaxChunks));
      }
      if (deflate_at >= 0 && values > 0) {
        CheckGzipChunks(ds, s.dims, chunk, chunk_bytes, deflate_at, fletcher_after, file, name);
      }
      return chunk_bytes;
    }
    default:
      fail(" has a virtual or unknown storage layout (refused)");
  }
  return 0;
}

/// Opens a dataset for streaming: a chunk cache that holds two of its
/// chunks, so reading step by step inflates each chunk once.
Handle OpenStreaming(hid_t parent, const std::string& path, std::uint64_t chunk_bytes,
                     const std::string& file) {
  Handle dapl = Own(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose, file, "open " + path);
  const std::size_t cache = std::max<std::uint64_t>(1 << 20, 2 * chunk_bytes);
  Ok(H5Pset_chunk_cache(dapl.get(), 521, cache, 0.75), file, "open " + path);
  return Own(H5Dopen2(parent, path.c_str(), dapl.get()), H5Dclose, file, "open " + path);
}

std::string Dims(const std::vector<hsize_t>& dims, const char* sep) {
  std::string s;
  for (std::size_t i = 0; i < dims.size(); ++i) s += (i ? sep : "") + std::to_string(dims[i]);
  return s;
}

/// A string read from an attribute or dataset element of string type.
std::string FixedString(const char* p, std::size_t n) {
  std::size_t len = 0;
  while (len < n && p[len] != '\0') ++len;
  std::string s(p, len);
  while (!s.empty() && s.back() == ' ') s.pop_back();  // H5T_STR_SPACEPAD
  return s;
}

/// An attribute as JSON: a string, an integer or a real scalar; null otherwise.
nlohmann::json ReadAttr(hid_t obj, const std::string& name, const std::string& file) {
  const std::string what = "read attribute " + name;
  Handle a = Own(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose, file, what);
  Handle type = Own(H5Aget_type(a.get()), H5Tclose, file, what);
  Handle space = Own(H5Aget_space(a.get()), H5Sclose, file, what);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return nullptr;
  const H5T_class_t c = H5Tget_class(type.get());
  const auto too_long = [&](std::size_t n) {
    return FormatError(file + ": attribute " + name + " is a string of " + std::to_string(n) +
                       " bytes, at most " + std::to_string(kMaxStringBytes));
  };
  if (c == H5T_STRING) {
    if (H5Tis_variable_str(type.get()) > 0) {
      // Its length is known only once read; it costs what the file holds.
      Handle mem = VlenString(file);
      char* p = nullptr;
      Ok(H5Aread(a.get(), mem.get(), &p), file, what);
      std::string s = p != nullptr ? p : "";
      H5free_memory(p);
      if (s.size() > kMaxStringBytes) throw too_long(s.size());
      return s;
    }
    const std::size_t n = H5Tget_size(type.get());
    if (n > kMaxStringBytes) throw too_long(n);
    std::string buf(n, '\0');
    Handle mem = Own(H5Tcopy(type.get()), H5Tclose, file, what);
    Ok(H5Aread(a.get(), mem.get(), buf.data()), file, what);
    return FixedString(buf.data(), n);
  }
  if (c == H5T_INTEGER) {
    if (H5Tget_sign(type.get()) == H5T_SGN_NONE) {
      std::uint64_t x = 0;
      Ok(H5Aread(a.get(), H5T_NATIVE_UINT64, &x), file, what);
      return x;
    }
    std::int64_t x = 0;
    Ok(H5Aread(a.get(), H5T_NATIVE_INT64, &x), file, what);
    return x;
  }
  if (c == H5T_FLOAT) {
    double x = 0;
    Ok(H5Aread(a.get(), H5T_NATIVE_DOUBLE, &x), file, what);
    return x;
  }
  return nullptr;
}

herr_t CollectName(hid_t, const char* name, const H5A_info_t*, void* names) {
  static_cast<std::vector<std::string>*>(names)->emplace_back(name);
  return 0;
}

nlohmann::json ReadAttrs(hid_t obj, const std::string& file) {
  H5O_info_t info;
  Ok(H5Oget_info2(obj, &info, H5O_INFO_NUM_ATTRS), file, "list attributes");
  if (info.num_attrs > kMaxAttributes) {
    throw FormatError(file + ": an object carries " + std::to_string(info.num_attrs) +
                      " attributes, at most " + std::to_string(kMaxAttributes));
  }
  std::vector<std::string> names;
  hsize_t at = 0;
  Ok(H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &at, CollectName, &names), file,
     "list attributes");
  nlohmann::json out = nlohmann::json::object();
  for (const std::string& name : names) {
    nlohmann::json v = ReadAttr(obj, name, file);
    if (!v.is_null()) out[name] = std::move(v);
  }
  return out;
}

/// A 1-D dataset of strings (fixed-length or variable-length).
std::vector<std::string> ReadStrings(hid_t parent, const std::string& link, const std::string& file,
                                     const std::string& path) {
  const std::string what = "read " + path;
  Handle ds = Own(H5Dopen2(parent, link.c_str(), H5P_DEFAULT), H5Dclose, file, what);
  Handle type = Own(H5Dget_type(ds.get()), H5Tclose, file, what);
  Handle space = Own(H5Dget_space(ds.get()), H5Sclose, file, what);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Sget_simple_extent_ndims(space.get()) != 1) {
    throw FormatError(file + ": " + path + " is not a 1-D list of demo names");
  }
  const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
  std::vector<std::string> out;
  if (n == 0) return out;
  if (n > kMaxMaskNames) {
    throw FormatError(file + ": " + path + " lists " + std::to_string(n) + " names, at most " +
                      std::to_string(kMaxMaskNames));
  }
  const auto long_names = [&](std::uint64_t bytes) {
    return FormatError(file + ": " + path + " holds names of " + std::to_string(bytes) +
                       " bytes, at most " + std::to_string(kMaxNameBytes) + " each");
  };
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem = VlenString(file);
    hsize_t bytes = 0;  // every string's bytes, asked before any is read
    Ok(H5Dvlen_get_buf_size(ds.get(), mem.get(), space.get(), &bytes), file, what);
    if (bytes > n * (kMaxNameBytes + 1)) throw long_names(bytes);
    std::vector<char*> p(n, nullptr);
    Ok(H5Dread(ds.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), file, what);
    for (char* s : p) out.emplace_back(s != nullptr ? s : "");
    H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, p.data());
    return out;
  }
  const std::size_t size = H5Tget_size(type.get());
  if (size > kMaxNameBytes) throw long_names(size);
  std::vector<char> buf(n * size);
  Handle mem = Own(H5Tcopy(type.get()), H5Tclose, file, what);
  Ok(H5Dread(ds.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), file, what);
  for (std::size_t i = 0; i < n; ++i) out.push_back(FixedString(buf.data() + i * size, size));
  return out;
}

std::optional<long> DemoNumber(const std::string& name) {
  if (name.rfind("demo_", 0) != 0 || name.size() == 5 || name.size() > 15) return std::nullopt;
  if (name.find_first_not_of("0123456789", 5) != std::string::npos) return std::nullopt;
  return std::stol(name.substr(5));
}

}  // namespace

void SilenceHdf5Errors() {
  // HDF5 registers H5close with atexit when it initialises. After a failed
  // H5Fclose (a full disk: dirty metadata that cannot be written) the file
  // id stays half closed, and that exit-time H5close segfaults on it. Every
  // id this code opens is closed by its Handle, so nothing needs the
  // library's shutdown: ask for none, before the first call initialises it.
  static const bool no_atexit = [] { return H5dont_atexit() >= 0; }();
  (void)no_atexit;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  H5PLset_loading_state(0);  // a file naming an unknown filter gets an error, not a plugin
}

// ---------------------------------------------------------------- writer

struct RobomimicWriter::Impl {
  std::string path;
  Handle file;
  Handle data;
  int gzip = 4;
  std::int64_t total = 0;
};

RobomimicWriter::RobomimicWriter(const std::string& path, const nlohmann::json& data_attrs,
                                 int gzip_level)
    : impl_(new Impl) {
  SilenceHdf5Errors();
  impl_->path = path;
  impl_->gzip = gzip_level;
  try {
    impl_->file = Own(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                      path, "create the file");
    impl_->data = Group(impl_->file.get(), "data", path);
    for (const auto& [k, v] : data_attrs.items()) WriteAttr(impl_->data.get(), k, v, path);
  } catch (...) {
    delete impl_;
    throw;
  }
}

RobomimicWriter::~RobomimicWriter() { delete impl_; }

void RobomimicWriter::Add(const RobomimicDemo& d) {
  const std::string& file = impl_->path;
  const std::size_t t = d.frames.size();
  if (t == 0 || d.joints.size() != t || d.actions.size() != t) {
    throw FormatError(file + ": " + d.name + " needs as many frames, joints and actions (>= 1)");
  }
  Handle g = Group(impl_->data.get(), d.name, file);
  WriteAttr(g.get(), "num_samples", static_cast<std::int64_t>(t), file);
  for (const auto& [k, v] : d.attrs.items()) WriteAttr(g.get(), k, v, file);
  {
    Handle obs = Group(g.get(), "obs", file);
    const Handle images = WriteObs(obs.get(), d, 0, impl_->gzip, file);
    Handle next = Group(g.get(), "next_obs", file);
    WriteObs(next.get(), d, 1, impl_->gzip, file, images.get());
  }
  const hsize_t n = t;
  {
    Handle ds = Dataset(g.get(), "actions", H5T_IEEE_F64LE, {n, kJointCount}, {}, 0, file);
    WriteRows(ds.get(), H5T_NATIVE_DOUBLE, 0, n, d.actions.front().data(), file,
              "write " + d.name + "/actions");
  }
  std::vector<double> rewards(t, 0.0);
  std::vector<std::int64_t> dones(t, 0);
  if (d.success) rewards.back() = 1.0;
  dones.back() = 1;
  {
    Handle ds = Dataset(g.get(), "rewards", H5T_IEEE_F64LE, {n}, {}, 0, file);
    WriteRows(ds.get(), H5T_NATIVE_DOUBLE, 0, n, rewards.data(), file, "write rewards");
  }
  Handle ds = Dataset(g.get(), "dones", H5T_STD_I64LE, {n}, {}, 0, file);
  WriteRows(ds.get(), H5T_NATIVE_INT64, 0, n, dones.data(), file, "write dones");
  impl_->total += static_cast<std::int64_t>(t);
}

void RobomimicWriter::Finish(const std::map<std::string, std::vector<std::string>>& masks) {
  const std::string& file = impl_->path;
  WriteAttr(impl_->data.get(), "total", impl_->total, file);
  impl_->data.Reset();
  if (!masks.empty()) {
    Handle mask = Group(impl_->file.get(), "mask", file);
    for (const auto& [key, names] : masks) {
      std::size_t width = 1;
      for (const std::string& s : names) width = std::max(width, s.size());
      Handle type = Own(H5Tcopy(H5T_C_S1), H5Tclose, file, "make a string type");
      Ok(H5Tset_size(type.get(), width), file, "make a string type");
      Ok(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), file, "make a string type");
      std::vector<char> buf(std::max<std::size_t>(1, names.size() * width), '\0');
      for (std::size_t i = 0; i < names.size(); ++i) {
        std::memcpy(buf.data() + i * width, names[i].data(), names[i].size());
      }
      Handle ds = Dataset(mask.get(), key, type.get(), {names.size()}, {}, 0, file);
      if (!names.empty()) {
        Ok(H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), file,
           "write mask/" + key);
      }
    }
  }
  Ok(H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL), file, "flush the file");
  const herr_t closed = H5Fclose(impl_->file.get());
  impl_->file = Handle();
  Ok(closed, file, "close the file");
}

// ---------------------------------------------------------------- reader

struct RobomimicReader::Impl {
  std::string path;
  Handle file;
  Handle data;
  RobomimicSummary summary;
};

namespace {

bool g_in_probe = false;  // the probe's child reads without probing again
std::chrono::milliseconds g_probe_limit = kDefaultProbeLimit;

extern "C" void ProbeCrashed(int) { _exit(3); }

/// HDF5 1.10 dereferences null on some damaged headers (an attribute table
/// in H5Aiterate2, found by fuzz_import) instead of failing, and on others
/// loops for ever (a global heap's collection list under H5HG_read, found by
/// fuzz_import too). So a child process first reads the file's metadata as
/// the reader will: the summary, every demo's datasets, attributes and
/// chunks (Check, Shapes, ReadMeta) and `info`'s actions. A child that dies,
/// or has not finished within the probe's limit (it is killed), refuses the
/// file; the parent then reads the same bytes the same way. Costs a fork and
/// one more read of the metadata and chunk index, never of the frames.
void ProbeInChild(const std::string& path) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw FormatError(path + ": cannot start the reader's probe (fork failed)");
  if (pid == 0) {
    struct sigaction sa {};
    sa.sa_handler = ProbeCrashed;
    sigemptyset(&sa.sa_mask);
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) sigaction(sig, &sa, nullptr);
#if defined(BCSTATION_SANITIZE)
    // Under the sanitizers HDF5's faults on a damaged file are reports (an
    // overlapping memcpy in H5HG_read, found by fuzz_import) and aborts: the
    // crash the probe exists to contain, not a finding in the station. The
    // child's report goes nowhere and a fuzzer's crash hook, inherited
    // through fork, does not record it; the parent refuses the file as ever.
    if (const int null = ::open("/dev/null", O_WRONLY); null >= 0) ::dup2(null, STDERR_FILENO);
    __sanitizer_set_report_path("stderr");
    __sanitizer_set_death_callback(nullptr);
#endif
    g_in_probe = true;
    try {
      const RobomimicReader r(path);
      for (const std::string& demo : r.summary().demos) {
        try {
          (void)r.Shapes(demo);
          (void)r.ReadMeta(demo);
          (void)r.Check(demo);
        } catch (const FormatError&) {
        }
      }
      (void)r.ActionRange();
    } catch (...) {
    }
    _exit(0);
  }
  // Poll the child up to the limit, from 1 ms apart to 20 ms (a sound
  // file's metadata takes milliseconds; a slow disk may take seconds).
  const auto deadline = std::chrono::steady_clock::now() + g_probe_limit;
  auto nap = std::chrono::microseconds(1000);
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      throw FormatError(path + ": the reader's probe was lost (" + std::strerror(errno) + ")");
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      const auto ms = g_probe_limit.count();
      throw FormatError(
          path + ": HDF5 did not finish reading its metadata in " +
          (ms % 1000 == 0 ? std::to_string(ms / 1000) + " s" : std::to_string(ms) + " ms") +
          " (a damaged file); refused");
    }
    std::this_thread::sleep_for(nap);
    nap = std::min(nap * 2, std::chrono::microseconds(20000));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw FormatError(path + ": HDF5 crashed reading it (a damaged file); refused");
  }
}

}  // namespace

void SetProbeLimit(std::chrono::milliseconds limit) { g_probe_limit = limit; }

RobomimicReader::RobomimicReader(const std::string& path) : impl_(new Impl) {
  SilenceHdf5Errors();
  try {
    impl_->path = path;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw FormatError(path + ": no such file");
    (void)RegularFileSize(path);  // a FIFO or device is refused before HDF5 opens it
    if (H5Fis_hdf5(path.c_str()) <= 0) {
      throw FormatError(path + ": not an HDF5 file, or it cannot be read");
    }
    if (!g_in_probe) ProbeInChild(path);
    impl_->file =
        Own(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, path, "open the file");
    if (KindOf(impl_->file.get(), "data") != H5I_GROUP) {
      throw FormatError(path + ": no group /data (not a robomimic dataset)");
    }
    impl_->data =
        Own(H5Gopen2(impl_->file.get(), "data", H5P_DEFAULT), H5Gclose, path, "open /data");
    RobomimicSummary& s = impl_->summary;
    s.data_attrs = ReadAttrs(impl_->data.get(), path);
    if (s.data_attrs.contains("env_args") && s.data_attrs["env_args"].is_string()) {
      s.env_args = s.data_attrs["env_args"].get<std::string>();
    }
    std::vector<std::pair<long, std::string>> demos;
    for (const std::string& name : Children(impl_->data.get(), path)) {
      const auto n = DemoNumber(name);
      if (n && KindOf(impl_->data.get(), name) == H5I_GROUP) demos.emplace_back(*n, name);
    }
    if (demos.empty()) throw FormatError(path + ": /data holds no demo_N groups");
    if (static_cast<std::int64_t>(demos.size()) > kMaxFileDemos) {
      throw FormatError(path + ": /data holds " + std::to_string(demos.size()) +
                        " demos, at most " + std::to_string(kMaxFileDemos));
    }
    std::sort(demos.begin(), demos.end());
    std::int64_t sum = 0;
    for (const auto& [n, name] : demos) {
      s.demos.push_back(name);
      Handle g = Own(H5Gopen2(impl_->data.get(), name.c_str(), H5P_DEFAULT), H5Gclose, path,
                     "open data/" + name);
      const nlohmann::json attrs = ReadAttrs(g.get(), path);
      std::int64_t samples = 0;
      if (attrs.contains("num_samples") && attrs["num_samples"].is_number_unsigned()) {
        samples =
            attrs["num_samples"].get<std::uint64_t>() > static_cast<std::uint64_t>(kMaxDemoSteps)
                ? kMaxDemoSteps + 1
                : attrs["num_samples"].get<std::int64_t>();
      } else if (attrs.contains("num_samples") && attrs["num_samples"].is_number_integer()) {
        samples = attrs["num_samples"].get<std::int64_t>();
      } else if (KindOf(g.get(), "actions") == H5I_DATASET) {
        const DatasetShape a = ShapeOf(g.get(), "actions", path);
        samples = a.dims.empty() || a.dims[0] > static_cast<hsize_t>(kMaxDemoSteps)
                      ? (a.dims.empty() ? 0 : kMaxDemoSteps + 1)
                      : static_cast<std::int64_t>(a.dims[0]);
      }
      if (samples < 0 || samples > kMaxDemoSteps) {
        throw FormatError(
            path + ": " + name + " has " +
            (samples < 0 ? std::to_string(samples) : "more than " + std::to_string(kMaxDemoSteps)) +
            " samples, need 0.." + std::to_string(kMaxDemoSteps));
      }
      s.samples[name] = samples;
      sum += samples;  // at most kMaxFileDemos * kMaxDemoSteps: no overflow
    }
    if (sum > kMaxFileSteps) {
      throw FormatError(path + ": its demos hold " + std::to_string(sum) + " steps, at most " +
                        std::to_string(kMaxFileSteps) + " per file");
    }
    s.total = s.data_attrs.contains("total") && s.data_attrs["total"].is_number_integer()
                  ? s.data_attrs["total"].get<std::int64_t>()
                  : sum;
    if (KindOf(impl_->file.get(), "mask") == H5I_GROUP) {
      Handle mask =
          Own(H5Gopen2(impl_->file.get(), "mask", H5P_DEFAULT), H5Gclose, path, "open /mask");
      const std::vector<std::string> keys = Children(mask.get(), path);
      if (keys.size() > kMaxMasks) {
        throw FormatError(path + ": /mask holds " + std::to_string(keys.size()) +
                          " filter keys, at most " + std::to_string(kMaxMasks));
      }
      for (const std::string& key : keys) {
        if (KindOf(mask.get(), key) != H5I_DATASET) continue;
        s.masks[key] = ReadStrings(mask.get(), key, path, "mask/" + key);
      }
    }
  } catch (...) {
    delete impl_;
    throw;
  }
}

RobomimicReader::~RobomimicReader() { delete impl_; }

const RobomimicSummary& RobomimicReader::summary() const { return impl_->summary; }

std::vector<KeyShape> RobomimicReader::Shapes(const std::string& demo) const {
  const std::string& file = impl_->path;
  Handle g = Own(H5Gopen2(impl_->data.get(), demo.c_str(), H5P_DEFAULT), H5Gclose, file,
                 "open data/" + demo);
  std::vector<KeyShape> out;
  for (const std::string& k : Children(g.get(), file)) {
    const H5I_type_t kind = KindOf(g.get(), k);
    if (kind == H5I_DATASET) {
      const DatasetShape s = ShapeOf(g.get(), k, file);
      out.push_back({k, {s.dims.begin(), s.dims.end()}, s.dtype});
    } else if (kind == H5I_GROUP) {
      Handle sub = Own(H5Gopen2(g.get(), k.c_str(), H5P_DEFAULT), H5Gclose, file, "open " + k);
      for (const std::string& m : Children(sub.get(), file)) {
        if (KindOf(sub.get(), m) != H5I_DATASET) continue;
        const DatasetShape s = ShapeOf(sub.get(), m, file);
        out.push_back({k + "/" + m, {s.dims.begin(), s.dims.end()}, s.dtype});
      }
    }
  }
  return out;
}

DemoLayout RobomimicReader::Check(const std::string& demo, const ImportKeys& keys) const {
  const std::string& file = impl_->path;
  const auto fail = [&](const std::string& what) { throw FormatError(file + ": " + what); };
  if (KindOf(impl_->data.get(), demo) != H5I_GROUP) fail("no group data/" + demo);
  Handle g = Own(H5Gopen2(impl_->data.get(), demo.c_str(), H5P_DEFAULT), H5Gclose, file,
                 "open data/" + demo);
  if (KindOf(g.get(), "obs") != H5I_GROUP) fail(demo + " has no obs group");
  Handle obs = Own(H5Gopen2(g.get(), "obs", H5P_DEFAULT), H5Gclose, file, "open " + demo + "/obs");
  std::map<std::string, DatasetShape> shapes;
  for (const std::string& k : Children(obs.get(), file)) {
    if (KindOf(obs.get(), k) == H5I_DATASET) shapes[k] = ShapeOf(obs.get(), k, file);
  }
  const auto is_image = [](const DatasetShape& s) {
    return s.dims.size() == 4 && s.dims[1] == kFrameSide && s.dims[2] == kFrameSide &&
           s.dims[3] == 3 && s.cls == H5T_INTEGER && s.size == 1 && !s.is_signed;
  };
  const auto is_joints = [](const DatasetShape& s) {
    return s.dims.size() == 2 && s.dims[1] == kJointCount && s.cls == H5T_FLOAT;
  };
  // Picks `wanted`, else `preferred`, else the only key `fits`; a 4-D /
  // 2-D key that does not fit is named when nothing fits.
  const auto pick = [&](const std::string& wanted, const std::string& preferred, auto fits,
                        std::size_t rank, const std::string& need,
                        const std::string& flag) -> std::string {
    if (!wanted.empty()) {
      if (!shapes.count(wanted)) fail(demo + "/obs has no key " + wanted);
      return wanted;
    }
    if (shapes.count(preferred)) return preferred;
    std::vector<std::string> fitting, near;
    for (const auto& [k, s] : shapes) {
      if (fits(s)) fitting.push_back(k);
      if (s.dims.size() == rank) near.push_back(k);
    }
    if (fitting.size() == 1) return fitting.front();
    if (fitting.size() > 1) {
      std::string names;
      for (const auto& k : fitting) names += (names.empty() ? "" : ", ") + k;
      fail(demo + "/obs has several " + need + " keys (" + names + "): choose one with " + flag);
    }
    if (near.size() == 1) return near.front();  // checked below, with the reason
    fail(demo + "/obs has no " + need + " key (e.g. " + preferred + ")");
    return {};
  };
  DemoLayout layout;
  layout.image_key =
      pick(keys.image, "wrist_rgb", is_image, 4, "(T,64,64,3) uint8 image", "--image-key");
  layout.joint_key = pick(keys.joints, "joint_pos", is_joints, 2, "(T,6) joint", "--joint-key");
  const DatasetShape& img = shapes[layout.image_key];
  const std::string img_name = demo + "/obs/" + layout.image_key;
  if (img.dims.size() != 4) {
    fail(img_name + " has shape (" + Dims(img.dims, ",") + "), need (T,64,64,3)");
  }
  if (img.dims[1] != kFrameSide || img.dims[2] != kFrameSide || img.dims[3] != 3) {
    fail(img_name + " is " + Dims({img.dims.begin() + 1, img.dims.end()}, "x") + ", need 64x64x3");
  }
  if (!is_image(img)) fail(img_name + " is " + img.dtype + ", need uint8");
  const DatasetShape& jnt = shapes[layout.joint_key];
  const std::string jnt_name = demo + "/obs/" + layout.joint_key;
  if (jnt.dims.size() != 2) {
    fail(jnt_name + " has shape (" + Dims(jnt.dims, ",") + "), need (T,6) joint positions");
  }
  if (jnt.dims[1] != kJointCount) {
    fail(jnt_name + " is " + std::to_string(jnt.dims[1]) + " wide, need 6 joints");
  }
  if (jnt.cls != H5T_FLOAT) fail(jnt_name + " is " + jnt.dtype + ", need float32 or float64");
  if (KindOf(g.get(), "actions") != H5I_DATASET) fail(demo + " has no actions");
  const DatasetShape act = ShapeOf(g.get(), "actions", file);
  if (act.dims.size() != 2) {
    fail(demo + "/actions has shape (" + Dims(act.dims, ",") + "), need (T,6)");
  }
  if (act.dims[1] != kJointCount) {
    fail(demo + "/actions is " + std::to_string(act.dims[1]) + " wide, need 6 (one per joint)");
  }
  if (act.cls != H5T_FLOAT) fail(demo + "/actions is " + act.dtype + ", need float32 or float64");
  const hsize_t t = img.dims[0];
  if (t == 0) fail(demo + " has no samples");
  if (jnt.dims[0] != t || act.dims[0] != t) {
    fail(demo + ": obs/" + layout.image_key + " has " + std::to_string(t) + " steps, obs/" +
         layout.joint_key + " " + std::to_string(jnt.dims[0]) + ", actions " +
         std::to_string(act.dims[0]));
  }
  if (t > static_cast<hsize_t>(kMaxDemoSteps)) {
    fail(demo + " has " + std::to_string(t) + " steps, at most " + std::to_string(kMaxDemoSteps));
  }
  for (const auto& [path, shape] :
       {std::pair{"obs/" + layout.image_key, img}, std::pair{"obs/" + layout.joint_key, jnt},
        std::pair{std::string("actions"), act}}) {
    Handle ds = Own(H5Dopen2(g.get(), path.c_str(), H5P_DEFAULT), H5Dclose, file,
                    "open " + demo + "/" + path);
    CheckHeld(ds.get(), shape, file, demo + "/" + path);
  }
  const auto samples = impl_->summary.samples.find(demo);
  if (samples != impl_->summary.samples.end() && samples->second != static_cast<std::int64_t>(t)) {
    fail(demo + ": num_samples is " + std::to_string(samples->second) + " but it has " +
         std::to_string(t) + " steps");
  }
  layout.samples = static_cast<int>(t);
  return layout;
}

RobomimicDemo RobomimicReader::ReadMeta(const std::string& demo) const {
  const std::string& file = impl_->path;
  Handle g = Own(H5Gopen2(impl_->data.get(), demo.c_str(), H5P_DEFAULT), H5Gclose, file,
                 "open data/" + demo);
  RobomimicDemo d;
  d.name = demo;
  if (KindOf(g.get(), "rewards") == H5I_DATASET) {
    const DatasetShape r = ShapeOf(g.get(), "rewards", file);
    const auto t = static_cast<hsize_t>(impl_->summary.samples.at(demo));
    if (r.dims.size() == 1 && r.dims[0] == t && t > 0 &&
        (r.cls == H5T_FLOAT || r.cls == H5T_INTEGER)) {
      Handle ds = Own(H5Dopen2(g.get(), "rewards", H5P_DEFAULT), H5Dclose, file, "open rewards");
      CheckHeld(ds.get(), r, file, demo + "/rewards");
      double last = 0.0;  // the last step only
      ReadRows(ds.get(), H5T_NATIVE_DOUBLE, t - 1, 1, &last, file, "read " + demo + "/rewards");
      d.success = last > 0.5;
    }
  }
  d.attrs = ReadAttrs(g.get(), file);
  d.attrs.erase("num_samples");
  return d;
}

void RobomimicReader::ForEachStep(const std::string& demo, const DemoLayout& layout,
                                  const std::function<void(const RobomimicStep&)>& visit) const {
  const std::string& file = impl_->path;
  Handle g = Own(H5Gopen2(impl_->data.get(), demo.c_str(), H5P_DEFAULT), H5Gclose, file,
                 "open data/" + demo);
  const std::string paths[3] = {"obs/" + layout.image_key, "obs/" + layout.joint_key, "actions"};
  Handle ds[3];
  for (int i = 0; i < 3; ++i) {
    const DatasetShape shape = ShapeOf(g.get(), paths[i], file);
    const std::uint64_t chunk = CheckHeld(
        Own(H5Dopen2(g.get(), paths[i].c_str(), H5P_DEFAULT), H5Dclose, file, "open " + paths[i])
            .get(),
        shape, file, demo + "/" + paths[i]);
    ds[i] = OpenStreaming(g.get(), paths[i], chunk, file);
  }
  std::vector<Frame> frames(kReadBlockSteps);
  std::vector<Joints> joints(kReadBlockSteps), actions(kReadBlockSteps);
  const auto t = static_cast<hsize_t>(layout.samples);
  for (hsize_t at = 0; at < t; at += kReadBlockSteps) {
    const hsize_t n = std::min<hsize_t>(kReadBlockSteps, t - at);
    ReadRows(ds[0].get(), H5T_NATIVE_UINT8, at, n, frames.data(), file,
             "read " + demo + "/" + paths[0]);
    ReadRows(ds[1].get(), H5T_NATIVE_DOUBLE, at, n, joints.data(), file,
             "read " + demo + "/" + paths[1]);
    ReadRows(ds[2].get(), H5T_NATIVE_DOUBLE, at, n, actions.data(), file,
             "read " + demo + "/" + paths[2]);
    for (hsize_t i = 0; i < n; ++i) {
      RobomimicStep step;
      step.index = static_cast<int>(at + i);
      step.frame = &frames[i];
      step.joints = joints[i];
      step.action = actions[i];
      for (int k = 0; k < kJointCount; ++k) {
        for (const auto& [v, path] :
             {std::pair{step.joints[k], &paths[1]}, std::pair{step.action[k], &paths[2]}}) {
          if (!std::isfinite(v)) {
            throw FormatError(file + ": " + demo + "/" + *path +
                              " has a non-finite value at step " + std::to_string(step.index));
          }
        }
      }
      visit(step);
    }
  }
}

RobomimicDemo RobomimicReader::Read(const std::string& demo, const DemoLayout& layout) const {
  RobomimicDemo d = ReadMeta(demo);
  ForEachStep(demo, layout, [&](const RobomimicStep& s) {
    d.frames.push_back(*s.frame);
    d.joints.push_back(s.joints);
    d.actions.push_back(s.action);
  });
  return d;
}

std::pair<double, double> RobomimicReader::ActionRange() const {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  const std::string& file = impl_->path;
  for (const std::string& demo : impl_->summary.demos) {
    Handle g = Own(H5Gopen2(impl_->data.get(), demo.c_str(), H5P_DEFAULT), H5Gclose, file,
                   "open data/" + demo);
    if (KindOf(g.get(), "actions") != H5I_DATASET) continue;
    const DatasetShape s = ShapeOf(g.get(), "actions", file);
    if (s.cls != H5T_FLOAT && s.cls != H5T_INTEGER) continue;
    const std::string name = demo + "/actions";
    if (s.dims.empty()) continue;
    if (s.dims[0] > static_cast<hsize_t>(kMaxDemoSteps)) {
      throw FormatError(file + ": " + name + " has " + std::to_string(s.dims[0]) +
                        " steps, at most " + std::to_string(kMaxDemoSteps));
    }
    std::uint64_t per_row = 1;
    for (std::size_t i = 1; i < s.dims.size(); ++i) {
      if (s.dims[i] > kMaxRowValues) per_row = kMaxRowValues + 1;
      per_row = std::min<std::uint64_t>(per_row * s.dims[i], kMaxRowValues + 1);
    }
    if (per_row > kMaxRowValues) {
      throw FormatError(file + ": " + name + " has more than " + std::to_string(kMaxRowValues) +
                        " values per step");
    }
    std::uint64_t chunk = 0;
    {
      Handle ds = Own(H5Dopen2(g.get(), "actions", H5P_DEFAULT), H5Dclose, file, "open " + name);
      chunk = CheckHeld(ds.get(), s, file, name);
    }
    Handle ds = OpenStreaming(g.get(), "actions", chunk, file);
    std::vector<double> v(kReadBlockSteps * per_row);
    for (hsize_t at = 0; at < s.dims[0]; at += kReadBlockSteps) {
      const hsize_t n = std::min<hsize_t>(kReadBlockSteps, s.dims[0] - at);
      ReadRows(ds.get(), H5T_NATIVE_DOUBLE, at, n, v.data(), file, "read " + name);
      for (std::size_t i = 0; i < n * per_row; ++i) {
        lo = std::min(lo, v[i]);
        hi = std::max(hi, v[i]);
      }
    }
  }
  return {lo, hi};
}

}  // namespace bc::formats
