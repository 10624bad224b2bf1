// Shared pieces of the rig writers (COLLADA, glTF): checks, normals, ids, numbers.
#pragma once
#include <algorithm>
#include <charconv>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "core/mesh.h"
#include "core/skeleton.h"

namespace meshrig::rig_export {

// Throws Error(invalid_skeleton) for a bad skeleton, Error(internal) when the weights
// do not have one row per input vertex or name a joint that does not exist, or when the
// mesh has no faces or a face index is out of range.
void check(const Mesh& mesh, const Skeleton& skeleton, const SkinWeights& weights);

// #input_V by 3 unit normals per input vertex: the area-weighted normal of its welded
// vertex (welded duplicates share it); (0,0,1) where undefined or unreferenced.
Eigen::MatrixXd input_normals(const Mesh& mesh);

// COLLADA's number lists of the mesh (positions and normals: 3 per input vertex; the
// triangles' <p>: VERTEX and NORMAL index per corner), without a trailing space.
std::string collada_positions(const Mesh& mesh);
std::string collada_normals(const Eigen::MatrixXd& normals);
std::string collada_triangles(const Mesh& mesh);

// One XML ID (NCName) per joint, derived from its name: characters outside
// [A-Za-z0-9_.-] become '_', a leading digit/'.'/'-' gets a '_' prefix, and repeats
// (also of `reserved`) get a suffix "_2", "_3", ...
std::vector<std::string> joint_ids(const Skeleton& skeleton, const std::vector<std::string>& reserved);

// Appends a number in its shortest round-trip form, then a space.
inline void append(std::string& s, double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v == 0 ? 0.0 : v);  // no "-0"
  s.append(buf, static_cast<std::size_t>(r.ptr - buf));  // (ptr, length): no _M_replace
  s.push_back(' ');
}
inline void append(std::string& s, float v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v == 0 ? 0.0f : v);
  s.append(buf, static_cast<std::size_t>(r.ptr - buf));  // (ptr, length): no _M_replace
  s.push_back(' ');
}
inline void append(std::string& s, int v) {
  char buf[16];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, static_cast<std::size_t>(r.ptr - buf));  // (ptr, length): no _M_replace
  s.push_back(' ');
}
// Asks for transparent huge pages on the 2 MB-aligned part of [p, p + n) before it is first
// touched (Linux; a no-op elsewhere): first-touch page faults of the big output buffers were
// a third of the export time on this VM.
void advise_huge_pages(void* p, std::size_t n);

// Reserves room for n bytes in s (no copy when it has them), with huge pages advised.
inline void reserve_huge(std::string& s, std::size_t n) {
  if (s.capacity() >= n) return;
  s.reserve(n);
  advise_huge_pages(s.data(), s.capacity());
}

// Text written straight into a buffer kept at least 32 bytes ahead of its end: to_chars
// formats each number in place (no per-number append call, which was a third of the JSON
// writer's instructions). take() returns the text written.
class TextBuffer {
 public:
  explicit TextBuffer(std::size_t expected = 0) {
    reserve_huge(buf_, expected + 64);
    buf_.resize(expected + 64);
  }
  void put(char c) {
    room(1);
    buf_[n_++] = c;
  }
  void put(std::string_view s) {
    room(s.size());
    std::memcpy(&buf_[n_], s.data(), s.size());
    n_ += s.size();
  }
  // As append(std::string&, float) without the space: shortest round-trip form, no "-0".
  void number(float v) {
    room(32);
    if (v == 0 || v == 1) {  // what to_chars writes for them
      buf_[n_++] = v == 0 ? '0' : '1';
      return;
    }
    n_ = std::size_t(std::to_chars(&buf_[n_], &buf_[n_] + 32, v).ptr - buf_.data());
  }
  void number(int v) {
    room(32);
    n_ = std::size_t(std::to_chars(&buf_[n_], &buf_[n_] + 32, v).ptr - buf_.data());
  }
  // printf's "%.9g" digits (std::to_chars with a precision is specified as that), no "-0".
  void number_g9(double v) {
    room(32);
    if (v == 0 || v == 1) {  // "%.9g" of them
      buf_[n_++] = v == 0 ? '0' : '1';
      return;
    }
    char* end = std::to_chars(&buf_[n_], &buf_[n_] + 32, v, std::chars_format::general, 9).ptr;
    n_ = std::size_t(end - buf_.data());
  }
  // A list item: the number, then a space (as append()).
  template <class T>
  void item(T v) {
    number(v);
    put(' ');
  }
  std::size_t size() const { return n_; }
  // The text; with drop_trailing_space, a list without its last space (as trimmed()).
  std::string take(bool drop_trailing_space = false) {
    if (drop_trailing_space && n_ > 0 && buf_[n_ - 1] == ' ') --n_;
    buf_.resize(n_);
    n_ = 0;
    return std::move(buf_);
  }

 private:
  void room(std::size_t k) {
    if (buf_.size() - n_ >= k + 32) return;
    reserve_huge(buf_, std::max(2 * buf_.size(), n_ + k + 64));
    buf_.resize(buf_.capacity());
  }
  std::string buf_;
  std::size_t n_ = 0;
};

// Drops the trailing space of an appended list.
inline std::string& trimmed(std::string& s) {
  if (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

}  // namespace meshrig::rig_export
