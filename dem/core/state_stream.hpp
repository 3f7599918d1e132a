#pragma once
// Byte streams for the run state a checkpoint keeps (docs/restart.md): each stateful part of a
// run (feeder, sinks, instruments, ...) writes its members into a StateWriter and reads them
// back, in the same order, from a StateReader. Raw host bytes (the checkpoint is little-endian
// on every machine burden runs on); doubles are copied bit for bit, so a restarted run goes on
// from exactly the numbers the stopped one had. The checkpoint file carries the checksum; a
// reader that runs out of bytes throws InputError naming its source.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "dem/core/types.hpp"

namespace burden::dem {

/// FNV-1a 64-bit hash: the checksum of a checkpoint and the fingerprint of a case.
inline std::uint64_t fnv1a_64(const char* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

/// Plain data the streams copy as bytes: trivially copyable types, and structs of doubles,
/// integers and Vec3 (standard layout, no pointers) such as an instrument's records.
template <class T>
constexpr bool kStreamable = std::is_trivially_copyable_v<T> || std::is_standard_layout_v<T>;

class StateWriter {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(kStreamable<T> && !std::is_pointer_v<T>);
    bytes_.append(reinterpret_cast<const char*>(static_cast<const void*>(&v)), sizeof(T));
  }
  template <class T>
  void array(const std::vector<T>& a) {
    static_assert(kStreamable<T> && !std::is_pointer_v<T>);
    pod(static_cast<std::uint64_t>(a.size()));
    bytes_.append(reinterpret_cast<const char*>(static_cast<const void*>(a.data())),
                  a.size() * sizeof(T));
  }
  void text(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    bytes_ += s;
  }
  /// Bytes as they are, without a count (a file's magic).
  void raw(const char* data, std::size_t n) { bytes_.append(data, n); }
  /// Unordered containers in key order, so that equal states give equal bytes.
  template <class K, class V>
  void map(const std::unordered_map<K, V>& m) {
    std::map<K, V> sorted(m.begin(), m.end());
    map(sorted);
  }
  template <class K, class V>
  void map(const std::map<K, V>& m) {
    pod(static_cast<std::uint64_t>(m.size()));
    for (const auto& [k, v] : m) {
      pod(k);
      pod(v);
    }
  }
  template <class K>
  void set(const std::unordered_set<K>& s) {
    std::vector<K> sorted(s.begin(), s.end());
    std::sort(sorted.begin(), sorted.end());
    array(sorted);
  }
  const std::string& bytes() const { return bytes_; }
  std::string release() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

class StateReader {
 public:
  /// `source` names the state in errors ("checkpoint_120.bin: feeder"); only the first `end`
  /// bytes are read (a file's trailing checksum is not state).
  /// The reader keeps a reference to `bytes`: a temporary would dangle (deleted overload).
  StateReader(std::string&&, std::string, std::size_t = std::string::npos) = delete;
  StateReader(const std::string& bytes, std::string source, std::size_t end = std::string::npos)
      : bytes_(bytes), source_(std::move(source)), end_(std::min(end, bytes.size())) {}

  /// The checkpoint format version the bytes were written in (dem/io/checkpoint.cpp), so that a
  /// part whose layout changed can still read an older checkpoint's state. A reader of bytes
  /// this program wrote itself (ranks' messages, a fresh checkpoint) keeps kCurrentFormat.
  static constexpr std::uint32_t kCurrentFormat = 0xFFFFFFFFu;
  void set_format_version(std::uint32_t v) { format_version_ = v; }
  std::uint32_t format_version() const { return format_version_; }

  template <class T>
  T pod() {
    static_assert(kStreamable<T> && !std::is_pointer_v<T>);
    T v;
    need(sizeof(T));
    std::memcpy(static_cast<void*>(&v), bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T>
  void pod(T& v) {
    v = pod<T>();
  }
  /// An array of `expected` entries (or, with `may_be_empty`, none).
  template <class T>
  void array(std::vector<T>& a, std::size_t expected, bool may_be_empty) {
    const std::size_t start = pos_;
    const auto n = pod<std::uint64_t>();
    if (n != expected && !(may_be_empty && n == 0))
      throw InputError(source_ + ": corrupt checkpoint (array of " + std::to_string(n) +
                       " entries, expected " + std::to_string(expected) + ")");
    pos_ = start;
    array(a);
  }
  template <class T>
  void array(std::vector<T>& a) {
    const auto n = count(sizeof(T));
    a.resize(n);
    // An empty vector's data() may be null, and memcpy to null is undefined even for 0 bytes.
    if (n > 0) std::memcpy(static_cast<void*>(a.data()), bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  std::string text() {
    const auto n = count(1);
    std::string s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  template <class M>
  void map(M& m) {
    using K = typename M::key_type;
    using V = typename M::mapped_type;
    const auto n = count(sizeof(K) + sizeof(V));
    m.clear();
    for (std::uint64_t k = 0; k < n; ++k) {
      const K key = pod<K>();
      m.emplace(key, pod<V>());
    }
  }
  template <class K>
  void set(std::unordered_set<K>& s) {
    std::vector<K> keys;
    array(keys);
    s = std::unordered_set<K>(keys.begin(), keys.end());
  }
  std::size_t position() const { return pos_; }
  /// Room for n entries of `entry_bytes` each in what is left; a count read from a damaged
  /// file may be near 2^64, so n * entry_bytes is never formed (it would wrap).
  void need_items(std::uint64_t n, std::size_t entry_bytes) const {
    if (entry_bytes > 0 && n > (end_ - pos_) / entry_bytes)
      throw InputError(source_ + ": corrupt checkpoint (state truncated)");
  }
  /// Every byte read: a state with bytes left over is not the state this program writes.
  void finish() const {
    if (pos_ != end_)
      throw InputError(source_ + ": corrupt checkpoint (state longer than this program reads)");
  }

 private:
  /// Reads an entry count and checks that `entry_bytes` each fit in what is left.
  std::uint64_t count(std::size_t entry_bytes) {
    const auto n = pod<std::uint64_t>();
    need_items(n, entry_bytes);
    return n;
  }
  void need(std::size_t n) const {
    if (n > end_ - pos_) throw InputError(source_ + ": corrupt checkpoint (state truncated)");
  }
  const std::string& bytes_;
  std::string source_;
  std::size_t end_;
  std::size_t pos_ = 0;
  std::uint32_t format_version_ = kCurrentFormat;
};

}  // namespace burden::dem
