// Brute-force k nearest neighbours of binary descriptors (ORB, AKAZE) under the Hamming
// distance: what cv::BFMatcher(cv::NORM_HAMMING).knnMatch(query, train, matches, k) gives,
// neighbour for neighbour (the same train indices, distances and order), without OpenCV's
// per-pair distance call and trace region. It follows OpenCV's batchDistance: every train row
// in order, a candidate enters the list only when strictly nearer than its last entry and goes
// behind the entries it ties with, so ties go to the lower train index. The distances are
// those of cv::norm(NORM_HAMMING) (bits set in the XOR), counted 64 bits at a time with the
// CPU's popcnt where it has one. Checked against BFMatcher in HammingKnn.* (tests/hamming_knn_test.cpp).
#pragma once

#include <opencv2/core.hpp>

#include <climits>
#include <cstdint>
#include <cstring>
#include <vector>

namespace qnav::matching {

namespace detail {

template <bool kPopcnt>
__attribute__((always_inline)) inline int hamming(const std::uint8_t* a, const std::uint8_t* b, int bytes) {
  int d = 0, i = 0;
  for (; i + 8 <= bytes; i += 8) {
    std::uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    d += __builtin_popcountll(x ^ y);
  }
  for (; i < bytes; ++i) d += __builtin_popcount(static_cast<unsigned>(a[i] ^ b[i]));
  return d;
}

// One query row against every train row, keeping the k nearest (OpenCV's insertion).
template <bool kPopcnt>
__attribute__((always_inline)) inline void nearest_rows(const std::uint8_t* q, const cv::Mat& train, int k, int* dist, int* idx) {
  for (int j = 0; j < train.rows; ++j) {
    const int d = hamming<kPopcnt>(q, train.ptr<std::uint8_t>(j), train.cols);
    if (d >= dist[k - 1]) continue;
    int m = k - 2;
    for (; m >= 0 && dist[m] > d; --m) {
      idx[m + 1] = idx[m];
      dist[m + 1] = dist[m];
    }
    idx[m + 1] = j;
    dist[m + 1] = d;
  }
}

// The same code built for CPUs with popcnt, chosen at run time (the build targets plain x86-64).
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("popcnt"))) inline void nearest_rows_popcnt(const std::uint8_t* q, const cv::Mat& train, int k,
                                                                    int* dist, int* idx) {
  nearest_rows<true>(q, train, k, dist, idx);
}
inline bool has_popcnt() {
  static const bool yes = __builtin_cpu_supports("popcnt");
  return yes;
}
#endif

}  // namespace detail

// query and train: CV_8U descriptor matrices, one descriptor per row, of the same width.
// For each query row, up to k matches (fewer when train has fewer rows), nearest first.
inline std::vector<std::vector<cv::DMatch>> hamming_knn(const cv::Mat& query, const cv::Mat& train, int k) {
  CV_Assert(query.type() == CV_8U && train.type() == CV_8U && query.cols == train.cols && k >= 1);
  std::vector<std::vector<cv::DMatch>> out(static_cast<size_t>(query.rows));
  std::vector<int> dist(static_cast<size_t>(k)), idx(static_cast<size_t>(k));
  for (int i = 0; i < query.rows; ++i) {
    std::fill(dist.begin(), dist.end(), INT_MAX);
    std::fill(idx.begin(), idx.end(), -1);
    const std::uint8_t* q = query.ptr<std::uint8_t>(i);
#if defined(__x86_64__) && defined(__GNUC__)
    if (detail::has_popcnt()) detail::nearest_rows_popcnt(q, train, k, dist.data(), idx.data());
    else detail::nearest_rows<false>(q, train, k, dist.data(), idx.data());
#else
    detail::nearest_rows<false>(q, train, k, dist.data(), idx.data());
#endif
    auto& row = out[static_cast<size_t>(i)];
    for (int m = 0; m < k && idx[m] >= 0; ++m) row.emplace_back(i, idx[m], 0, static_cast<float>(dist[m]));
  }
  return out;
}

}  // namespace qnav::matching
