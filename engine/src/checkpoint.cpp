#include "agglofit/engine/checkpoint.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <type_traits>

#include "agglofit/engine/file_publish.h"
#include "agglofit/engine/observables.h"

namespace agglofit::engine {

namespace {

// A bond record of format 3: ParallelBondState without the damage that format 4 appends.
struct ParallelBondStateV3 {
  double rb, kn_b, kt_b, sigma_c, tau_c, fn;
  Vec3 ft;
  double mn;
  Vec3 mt;
};
static_assert(sizeof(ParallelBondStateV3) == 13 * sizeof(double), "format 3 bonds are 13 packed doubles");
static_assert(sizeof(ParallelBondState) == 14 * sizeof(double), "format 4 bonds are 14 packed doubles");

constexpr char kMagic[16] = {'A', 'G', 'G', 'L', 'O', 'F', 'I', 'T', '-', 'C', 'K', 'P', 'T', 0, 0, 0};

// The payload goes straight to the file, never into a buffer: Serialise runs twice, first with no
// stream to count and hash it (the header holds its length, the file ends with its checksum), then
// with the file's stream. A checkpoint of a large tablet thus costs no memory beside the state.
class Writer {
 public:
  explicit Writer(std::ostream* out) : out_(out) {}
  template <class T>
  void Put(const T& v) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    Raw(&v, sizeof(T));
  }
  void Put(const Vec3& v) { Raw(v.data(), sizeof(Vec3)); }
  void Put(const std::string& s) {
    Put<std::uint64_t>(s.size());
    Raw(s.data(), s.size());
  }
  // Arrays of packed doubles/integers (Vec3, ContactHistory, ParallelBondState have no padding).
  template <class T>
  void PutArray(const std::vector<T>& v) {
    Put<std::uint64_t>(v.size());
    Raw(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::uint64_t size() const { return size_; }
  std::uint64_t checksum() const { return hash_; }

 private:
  void Raw(const void* p, std::size_t n) {
    if (n == 0) return;
    size_ += n;
    hash_ = Fnv1a(p, n, hash_);
    if (out_) out_->write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
  }
  std::ostream* out_;
  std::uint64_t size_ = 0;
  std::uint64_t hash_ = Fnv1a(nullptr, 0);
};

// The payload is read from the file in chunks and hashed as it is consumed, so that a resumed run
// holds no copy of the file beside the state being built. Every count is checked against the bytes
// left before anything is allocated for it.
class Reader {
 public:
  Reader(std::istream& in, std::uint64_t length, std::string path) : in_(in), length_(length), path_(std::move(path)) {}
  template <class T>
  T Get(const char* what) {
    T v;
    Raw(&v, sizeof(T), what);
    return v;
  }
  Vec3 GetVec3(const char* what) {
    Vec3 v;
    Raw(v.data(), sizeof(Vec3), what);
    return v;
  }
  std::string GetString(const char* what) {
    const auto n = Get<std::uint64_t>(what);
    Need(n, what);
    std::string s(n, '\0');
    Raw(s.data(), n, what);
    return s;
  }
  template <class T>
  void GetArray(std::vector<T>& v, const char* what) {
    const auto n = Get<std::uint64_t>(what);
    // Compared as a count, not as bytes: a huge count must not wrap n * sizeof(T) into a small size.
    if (n > (length_ - pos_) / sizeof(T))
      throw CheckpointError(path_ + ": payload ends inside '" + what + "' (file damaged)");
    v.resize(n);
    if (n == 0) return;  // an empty vector's data() may be null, which memcpy must not get
    Raw(reinterpret_cast<char*>(v.data()), n * sizeof(T), what);
  }
  bool AtEnd() const { return pos_ == length_; }
  // The checksum of the payload read so far, or (HashRest) of all of it.
  std::uint64_t hash() const { return hash_; }
  std::uint64_t HashRest() {
    std::vector<char> rest(std::min<std::uint64_t>(kChunk, length_ - pos_));
    while (!AtEnd()) Raw(rest.data(), std::min<std::uint64_t>(rest.size(), length_ - pos_), "the payload");
    return hash_;
  }
  const std::string& path() const { return path_; }

 private:
  static constexpr std::size_t kChunk = std::size_t{1} << 20;
  void Need(std::uint64_t n, const char* what) {
    if (n > length_ - pos_)
      throw CheckpointError(path_ + ": payload ends inside '" + what + "' (file damaged)");
  }
  void Raw(void* dst, std::size_t n, const char* what) {
    Need(n, what);
    char* p = static_cast<char*>(dst);
    while (n > 0) {
      if (at_ == buf_.size()) {
        if (n >= kChunk) {  // a large array: straight from the file into its place
          Read(p, n);
          Consumed(p, n);
          return;
        }
        buf_.resize(std::min<std::uint64_t>(kChunk, length_ - read_));
        Read(buf_.data(), buf_.size());
        at_ = 0;
      }
      const std::size_t take = std::min(n, buf_.size() - at_);
      std::memcpy(p, buf_.data() + at_, take);
      at_ += take;
      Consumed(p, take);
      p += take;
      n -= take;
    }
  }
  void Read(char* p, std::size_t n) {
    if (!in_.read(p, static_cast<std::streamsize>(n))) throw CheckpointError(path_ + ": cannot read checkpoint");
    read_ += n;
  }
  void Consumed(const char* p, std::size_t n) {
    hash_ = Fnv1a(p, n, hash_);
    pos_ += n;
  }
  std::istream& in_;
  std::uint64_t length_;
  std::string path_;
  std::vector<char> buf_;
  std::size_t at_ = 0;         // next unread byte of buf_
  std::uint64_t pos_ = 0;      // payload bytes consumed
  std::uint64_t read_ = 0;     // payload bytes taken from the file
  std::uint64_t hash_ = Fnv1a(nullptr, 0);
};

void Serialise(const State& s, const std::string& metadata, Writer& w) {
  w.Put(metadata);
  w.Put(s.domain.lo);
  w.Put(s.domain.hi);
  for (bool b : s.domain.periodic) w.Put<std::uint8_t>(b);
  w.Put(s.time);
  w.Put(s.step);
  w.Put(s.list_builds);
  w.Put(s.steps_since_build);
  w.Put<std::uint8_t>(s.forces_valid);
  const Particles& p = s.particles;
  w.PutArray(p.place); w.PutArray(p.motion); w.PutArray(p.load); w.PutArray(p.mass); w.PutArray(p.id);
  w.PutArray(s.x_at_build);
  w.PutArray(s.pairs.first); w.PutArray(s.pairs.second); w.PutArray(s.pairs.image); w.PutArray(s.pairs.history);
  w.PutArray(s.pairs.schedule.start); w.PutArray(s.pairs.schedule.pairs);
  w.PutArray(s.pairs.schedule.strip_start);
  w.Put<std::uint64_t>(s.walls.size());
  for (const Wall& wall : s.walls) {
    w.Put(wall.name);
    w.Put(wall.shape);
    w.Put(wall.point);
    w.Put(wall.normal);
    w.Put(wall.radius);
    w.Put(wall.velocity);
    w.Put(wall.radial_speed);
    w.Put<std::uint8_t>(wall.active);
    w.Put(wall.force);
    w.PutArray(wall.history);
  }
  const Bonds& b = s.bonds;
  w.Put<std::uint8_t>(b.formed);
  w.PutArray(b.first); w.PutArray(b.second); w.PutArray(b.image); w.PutArray(b.state); w.PutArray(b.intact);
  w.Put<std::uint64_t>(b.breaks.size());
  for (const BondBreakEvent& e : b.breaks) {
    w.Put(e.id_i);
    w.Put(e.id_j);
    w.Put(e.position);
    w.Put(e.time);
    w.Put(e.step);
    w.Put(e.mode);
  }
}

State Deserialise(Reader& r, std::uint32_t version, std::string& metadata) {
  State s;
  metadata = r.GetString("metadata");
  s.domain.lo = r.GetVec3("domain");
  s.domain.hi = r.GetVec3("domain");
  for (bool& b : s.domain.periodic) b = r.Get<std::uint8_t>("domain") != 0;
  s.time = r.Get<double>("time");
  s.step = r.Get<std::int64_t>("step");
  s.list_builds = r.Get<std::uint64_t>("list builds");
  s.steps_since_build = r.Get<std::int64_t>("steps since build");
  s.forces_valid = r.Get<std::uint8_t>("forces") != 0;
  Particles& p = s.particles;
  r.GetArray(p.place, "particles"); r.GetArray(p.motion, "particles"); r.GetArray(p.load, "particles");
  r.GetArray(p.mass, "particles"); r.GetArray(p.id, "particles");
  r.GetArray(s.x_at_build, "neighbour list");
  r.GetArray(s.pairs.first, "contacts"); r.GetArray(s.pairs.second, "contacts");
  r.GetArray(s.pairs.image, "contacts"); r.GetArray(s.pairs.history, "contacts");
  r.GetArray(s.pairs.schedule.start, "contacts"); r.GetArray(s.pairs.schedule.pairs, "contacts");
  r.GetArray(s.pairs.schedule.strip_start, "contacts");
  const auto n_walls = r.Get<std::uint64_t>("walls");
  for (std::uint64_t k = 0; k < n_walls; ++k) {
    Wall wall;
    wall.name = r.GetString("wall");
    wall.shape = r.Get<WallShape>("wall");
    wall.point = r.GetVec3("wall");
    wall.normal = r.GetVec3("wall");
    wall.radius = r.Get<double>("wall");
    wall.velocity = r.GetVec3("wall");
    wall.radial_speed = r.Get<double>("wall");
    wall.active = r.Get<std::uint8_t>("wall") != 0;
    wall.force = r.GetVec3("wall");
    r.GetArray(wall.history, "wall");
    s.walls.push_back(std::move(wall));
  }
  Bonds& b = s.bonds;
  b.formed = r.Get<std::uint8_t>("bonds") != 0;
  r.GetArray(b.first, "bonds"); r.GetArray(b.second, "bonds"); r.GetArray(b.image, "bonds");
  if (version < 3 && !b.first.empty())
    throw CheckpointError(r.path() + ": checkpoint format version " + std::to_string(version) +
                          " holds bonds without their own strengths; this build reads bonds from version 3 on");
  if (version >= 4) {
    r.GetArray(b.state, "bonds");
  } else {
    std::vector<ParallelBondStateV3> old;
    r.GetArray(old, "bonds");
    b.state.resize(old.size());
    for (std::size_t k = 0; k < old.size(); ++k) {
      const ParallelBondStateV3& o = old[k];
      ParallelBondState& n = b.state[k];
      n.rb = o.rb;
      n.kn_b = o.kn_b;
      n.kt_b = o.kt_b;
      n.sigma_c = o.sigma_c;
      n.tau_c = o.tau_c;
      n.fn = o.fn;
      n.ft = o.ft;
      n.mn = o.mn;
      n.mt = o.mt;  // damage stays 0: format 3 knew no softening
    }
  }
  r.GetArray(b.intact, "bonds");
  const auto n_breaks = r.Get<std::uint64_t>("bond breaks");
  for (std::uint64_t k = 0; k < n_breaks; ++k) {
    BondBreakEvent e;
    e.id_i = r.Get<std::int64_t>("bond breaks");
    e.id_j = r.Get<std::int64_t>("bond breaks");
    e.position = r.GetVec3("bond breaks");
    e.time = r.Get<double>("bond breaks");
    e.step = r.Get<std::int64_t>("bond breaks");
    e.mode = r.Get<BondBreak>("bond breaks");
    b.breaks.push_back(e);
  }
  return s;
}

}  // namespace

void SaveCheckpoint(const std::string& path, const State& state, const std::string& metadata) {
  Writer count(nullptr);
  Serialise(state, metadata, count);
  const std::uint64_t length = count.size(), sum = count.checksum();
  try {
    // A temporary name of this process and call: two processes saving one checkpoint never share it.
    PublishFile(path, [&](std::ostream& out) {
      out.write(kMagic, sizeof(kMagic));
      out.write(reinterpret_cast<const char*>(&kCheckpointVersion), sizeof(kCheckpointVersion));
      out.write(reinterpret_cast<const char*>(&length), sizeof(length));
      Writer w(&out);
      Serialise(state, metadata, w);
      // The state is the caller's and cannot change in between; a mismatch is a bug, not bad input.
      if (w.size() != length || w.checksum() != sum) throw std::logic_error(path + ": the state changed while it was saved");
      out.write(reinterpret_cast<const char*>(&sum), sizeof(sum));
    });
  } catch (const std::runtime_error& e) {
    throw CheckpointError(e.what());
  }
}

LoadedCheckpoint LoadCheckpoint(const std::string& path) {
  // A directory opens and seeks like a file (to a huge end on some file systems): only a regular
  // file's size is the number of bytes to read.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw CheckpointError(path + (std::filesystem::exists(path, ec) ? ": cannot open checkpoint (not a regular file)"
                                                                    : ": cannot open checkpoint (no such file)"));
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) throw CheckpointError(path + ": cannot open checkpoint");
  constexpr std::size_t kHeader = sizeof(kMagic) + sizeof(std::uint32_t) + sizeof(std::uint64_t);
  char header[kHeader];
  if (size < kHeader || !in.read(header, kHeader) || std::memcmp(header, kMagic, sizeof(kMagic)) != 0)
    throw CheckpointError(path + ": not an agglofit checkpoint (bad magic)");
  std::uint32_t version;
  std::memcpy(&version, header + sizeof(kMagic), sizeof(version));
  if (version < kOldestReadableCheckpointVersion || version > kCheckpointVersion)
    throw CheckpointError(path + ": checkpoint format version " + std::to_string(version) + ", this build reads versions " +
                          std::to_string(kOldestReadableCheckpointVersion) + " to " + std::to_string(kCheckpointVersion));
  std::uint64_t length;
  std::memcpy(&length, header + sizeof(kMagic) + sizeof(version), sizeof(length));
  // Compared without adding to `length` first: a huge length would wrap the sum onto the file size.
  if (size < kHeader + sizeof(std::uint64_t) || length != size - kHeader - sizeof(std::uint64_t))
    throw CheckpointError(path + ": truncated or padded: " + std::to_string(size) + " bytes, header says " +
                          (length > size ? "more" : std::to_string(kHeader + length + sizeof(std::uint64_t))));
  std::uint64_t sum;
  if (!in.seekg(static_cast<std::streamoff>(kHeader + length)) || !in.read(reinterpret_cast<char*>(&sum), sizeof(sum)) ||
      !in.seekg(static_cast<std::streamoff>(kHeader)))
    throw CheckpointError(path + ": cannot read checkpoint");
  const CheckpointError damaged(path + ": checksum mismatch (file damaged)");
  Reader r(in, length, path);
  LoadedCheckpoint out;
  try {
    out.state = Deserialise(r, version, out.metadata);
    if (!r.AtEnd()) throw CheckpointError(path + ": trailing bytes after the state");
  } catch (const CheckpointError&) {
    // A damaged byte can stop the parse before the checksum is known: the checksum names it.
    if (r.HashRest() != sum) throw damaged;
    throw;
  }
  if (r.hash() != sum) throw damaged;
  CheckStateConsistent(out.state, path);
  out.state.bonds.Reindex(out.state.particles.size());
  return out;
}

}  // namespace agglofit::engine
