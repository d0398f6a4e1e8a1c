// Little helpers to build and parse the binary payloads of the rollout log (host byte order, which
// is little-endian on every target lsps builds for; the header's version word guards the layout).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace lsps::learner::store {

class ByteWriter {
 public:
  template <class T>
  void put(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&value);
    bytes_.append(p, sizeof(T));
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    bytes_.append(s);
  }
  // Rows and columns, then the values column by column.
  template <class Derived>
  void put_matrix(const Eigen::DenseBase<Derived>& m) {
    put(static_cast<std::int32_t>(m.rows()));
    put(static_cast<std::int32_t>(m.cols()));
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      for (Eigen::Index r = 0; r < m.rows(); ++r) put(static_cast<double>(m(r, c)));
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class ByteReader {
 public:
  ByteReader(const char* data, std::size_t size) : data_(data), size_(size) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T value;
    std::memcpy(&value, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string get_string() {
    const auto n = get<std::uint32_t>();
    need(n);
    std::string s(data_ + pos_, n);
    pos_ += n;
    return s;
  }
  Eigen::MatrixXd get_matrix() {
    const auto rows = get<std::int32_t>();
    const auto cols = get<std::int32_t>();
    if (rows < 0 || cols < 0 || static_cast<std::int64_t>(rows) * cols > 100'000'000)
      throw std::runtime_error("matrix size out of range");
    need(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) * sizeof(double));
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index c = 0; c < cols; ++c)
      for (Eigen::Index r = 0; r < rows; ++r) m(r, c) = get<double>();
    return m;
  }
  bool at_end() const { return pos_ == size_; }

 private:
  void need(std::size_t n) const {
    if (size_ - pos_ < n) throw std::runtime_error("record shorter than its contents");
  }
  const char* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace lsps::learner::store
