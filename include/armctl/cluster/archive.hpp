#pragma once

// The bytes ranks send each other: a Writer appends values, a Reader takes them back in the
// same order. A struct is written by one function that names its fields once,
//
//   template <class Archive> void Fields(Archive& a, LqrResult& r) { a(r.status, r.K, r.P); }
//
// found by argument-dependent lookup and used by both, so that writing and reading cannot
// disagree. Numbers travel as their bytes (doubles bit for bit: the merge is exact), which
// assumes ranks of one byte order and word size, as every cluster of one architecture is.

#include <Eigen/Core>
#include <complex>
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "armctl/cluster/cluster.hpp"

namespace armctl::cluster {

/// A message that ends early or holds an impossible size: a bug or a corrupted transfer.
class MessageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
template <class T>
struct IsEigenDense : std::false_type {};
template <class S, int R, int C, int O, int MR, int MC>
struct IsEigenDense<Eigen::Matrix<S, R, C, O, MR, MC>> : std::true_type {};
template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};
template <class T>
struct IsVariant : std::false_type {};
template <class... T>
struct IsVariant<std::variant<T...>> : std::true_type {};
template <class T>
inline constexpr bool kIsRaw = std::is_arithmetic_v<T> || std::is_enum_v<T>;
}  // namespace detail

class Writer {
 public:
  static constexpr bool kReading = false;

  /// Appends each value: numbers, enums, strings, Eigen matrices, optionals, vectors,
  /// variants, and structs with a Fields function.
  template <class... T>
  void operator()(const T&... values) {
    (Put(values), ...);
  }

  const std::string& bytes() const { return bytes_; }
  std::string Take() { return std::move(bytes_); }

 private:
  // An empty matrix's data() may be null: nothing to copy then (memcpy of null is undefined).
  void Raw(const void* p, size_t n) {
    if (n > 0) bytes_.append(static_cast<const char*>(p), n);
  }
  void Count(size_t n) {
    const auto v = static_cast<std::uint64_t>(n);
    Raw(&v, sizeof v);
  }

  template <class T>
  void Put(const T& v) {
    if constexpr (detail::kIsRaw<T>) {
      Raw(&v, sizeof v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      Count(v.size());
      Raw(v.data(), v.size());
    } else if constexpr (detail::IsEigenDense<T>::value) {
      Count(static_cast<size_t>(v.rows()));
      Count(static_cast<size_t>(v.cols()));
      Raw(v.data(), sizeof(typename T::Scalar) * static_cast<size_t>(v.size()));
    } else if constexpr (detail::IsOptional<T>::value) {
      Put(v.has_value());
      if (v) Put(*v);
    } else if constexpr (detail::IsVector<T>::value) {
      Count(v.size());
      for (const auto& x : v) Put(x);
    } else if constexpr (detail::IsVariant<T>::value) {
      Count(v.index());
      std::visit([this](const auto& x) { this->Put(x); }, v);
    } else {
      Fields(*this, const_cast<T&>(v));  // NOLINT: Fields only reads when writing
    }
  }

  std::string bytes_;
};

class Reader {
 public:
  static constexpr bool kReading = true;

  explicit Reader(std::string_view bytes) : bytes_(bytes) {}

  /// Takes each value back, in the order they were written.
  template <class... T>
  void operator()(T&... values) {
    (Get(values), ...);
  }

  /// True when every byte was read.
  bool done() const { return at_ == bytes_.size(); }

 private:
  void Raw(void* p, size_t n) {
    if (n > bytes_.size() - at_) throw MessageError("cluster: a message ends early");
    if (n == 0) return;
    std::memcpy(p, bytes_.data() + at_, n);
    at_ += n;
  }
  // A count of items of at least `item` bytes each: never more than the bytes left.
  size_t Count(size_t item) {
    std::uint64_t v = 0;
    Raw(&v, sizeof v);
    if (item > 0 && v > (bytes_.size() - at_) / item) {
      throw MessageError("cluster: a message holds an impossible size");
    }
    return static_cast<size_t>(v);
  }

  template <class T, size_t... I>
  void GetVariant(T& v, size_t index, std::index_sequence<I...>) {
    const bool found = ((index == I ? (Get(v.template emplace<I>()), true) : false) || ...);
    if (!found) throw MessageError("cluster: a message holds an unknown alternative");
  }

  template <class T>
  void Get(T& v) {
    if constexpr (detail::kIsRaw<T>) {
      Raw(&v, sizeof v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      v.resize(Count(1));
      Raw(v.data(), v.size());
    } else if constexpr (detail::IsEigenDense<T>::value) {
      using S = typename T::Scalar;
      const size_t rows = Count(0), cols = Count(0);
      if (rows != 0 && cols > (bytes_.size() - at_) / sizeof(S) / rows) {
        throw MessageError("cluster: a message holds an impossible size");
      }
      if ((T::RowsAtCompileTime != Eigen::Dynamic &&
           rows != static_cast<size_t>(T::RowsAtCompileTime)) ||
          (T::ColsAtCompileTime != Eigen::Dynamic &&
           cols != static_cast<size_t>(T::ColsAtCompileTime))) {
        throw MessageError("cluster: a message holds a matrix of the wrong shape");
      }
      v.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
      Raw(v.data(), sizeof(S) * rows * cols);
    } else if constexpr (detail::IsOptional<T>::value) {
      bool has = false;
      Get(has);
      if (has) {
        Get(v.emplace());
      } else {
        v.reset();
      }
    } else if constexpr (detail::IsVector<T>::value) {
      v.clear();
      v.resize(Count(1));
      for (auto& x : v) Get(x);
    } else if constexpr (detail::IsVariant<T>::value) {
      GetVariant(v, Count(0), std::make_index_sequence<std::variant_size_v<T>>());
    } else {
      Fields(*this, v);
    }
  }

  std::string_view bytes_;
  size_t at_ = 0;
};

/// The bytes of `values` (Writer).
template <class... T>
std::string Pack(const T&... values) {
  Writer w;
  w(values...);
  return w.Take();
}

/// `values` back from `bytes`, which must hold exactly them. @throws MessageError otherwise.
template <class... T>
void Unpack(std::string_view bytes, T&... values) {
  Reader r(bytes);
  r(values...);
  if (!r.done()) throw MessageError("cluster: a message holds more than was read");
}

/// Rank 0 gets every rank's share of a phase's results, in place: `each(rank, archive)` must
/// pass to `archive` the values rank `rank` computed, in the same order on every rank (on the
/// sender a Writer, on rank 0 a Reader per other rank). Collective; nothing on one process.
template <class Each>
void GatherShares(const Cluster& cluster, Each&& each) {
  if (cluster.size() == 1) return;
  Writer mine;
  each(cluster.rank(), mine);
  const std::vector<std::string> parts = cluster.Gather(mine.Take());
  for (size_t rank = 1; rank < parts.size(); ++rank) {
    Reader in(parts[rank]);
    each(static_cast<int>(rank), in);
    if (!in.done()) throw MessageError("cluster: a share holds more than was read");
  }
}

/// GatherShares of one vector whose index k rank r computed when k is in JobsOf(size, r):
/// rank 0 then holds every entry, the others keep their own.
template <class T>
void GatherJobs(const Cluster& cluster, std::vector<T>* values) {
  GatherShares(cluster, [&](int rank, auto&& archive) {
    for (const size_t k : JobsOf(values->size(), rank, cluster.size())) archive((*values)[k]);
  });
}

/// GatherShares, but every rank gets every share.
template <class Each>
void AllGatherShares(const Cluster& cluster, Each&& each) {
  if (cluster.size() == 1) return;
  Writer mine;
  each(cluster.rank(), mine);
  const std::vector<std::string> parts = AllGather(cluster, mine.Take());
  for (int rank = 0; rank < cluster.size(); ++rank) {
    if (rank == cluster.rank()) continue;
    Reader in(parts[static_cast<size_t>(rank)]);
    each(rank, in);
    if (!in.done()) throw MessageError("cluster: a share holds more than was read");
  }
}

}  // namespace armctl::cluster
