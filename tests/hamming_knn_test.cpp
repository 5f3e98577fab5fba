// The binary-descriptor matcher of the keypoint matchers (plugins/orb_matcher/hamming_knn.hpp)
// against OpenCV's cv::BFMatcher(NORM_HAMMING).knnMatch: the same neighbours, distances and
// order for k = 1, 2, 3, on random descriptors, on descriptors with few bits (so that many
// distances tie), on repeated rows, on ORB's own descriptors of a textured image, at the widths
// of ORB (32 bytes), AKAZE (61) and an odd 5, and with fewer train rows than k; and the
// popcnt and plain builds of the distance agree.
#include <gtest/gtest.h>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <random>
#include <vector>

#include "hamming_knn.hpp"

namespace qnav::matching {
namespace {

void expect_as_bfmatcher(const cv::Mat& query, const cv::Mat& train, int k, const std::string& what) {
  std::vector<std::vector<cv::DMatch>> ref;
  cv::BFMatcher(cv::NORM_HAMMING).knnMatch(query, train, ref, k);
  const auto got = hamming_knn(query, train, k);
  ASSERT_EQ(got.size(), ref.size()) << what;
  for (size_t i = 0; i < ref.size(); ++i) {
    ASSERT_EQ(got[i].size(), ref[i].size()) << what << ", query " << i;
    for (size_t m = 0; m < ref[i].size(); ++m) {
      EXPECT_EQ(got[i][m].queryIdx, ref[i][m].queryIdx) << what;
      EXPECT_EQ(got[i][m].trainIdx, ref[i][m].trainIdx) << what << ", query " << i << " neighbour " << m;
      EXPECT_EQ(got[i][m].imgIdx, ref[i][m].imgIdx) << what;
      EXPECT_EQ(got[i][m].distance, ref[i][m].distance) << what << ", query " << i << " neighbour " << m;
    }
  }
}

cv::Mat descriptors(int rows, int cols, std::mt19937& rng, bool few_bits) {
  cv::Mat d(rows, cols, CV_8U);
  std::uniform_int_distribution<int> byte(0, 255), sparse(0, 3);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) d.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(few_bits ? sparse(rng) : byte(rng));
  return d;
}

TEST(HammingKnn, GivesBFMatchersNeighboursDistancesAndTies) {
  std::mt19937 rng(11);
  for (int cols : {32, 61, 5})
    for (bool few_bits : {false, true})
      for (int k : {1, 2, 3}) {
        const cv::Mat q = descriptors(150, cols, rng, few_bits), t = descriptors(220, cols, rng, few_bits);
        expect_as_bfmatcher(q, t, k, std::to_string(cols) + " bytes, few bits " + std::to_string(few_bits) + ", k " +
                                         std::to_string(k));
      }
  // Repeated train rows: equal distances to several rows, the lower index first.
  cv::Mat t = descriptors(40, 32, rng, false);
  cv::Mat repeated;
  cv::vconcat(std::vector<cv::Mat>{t, t, t}, repeated);
  expect_as_bfmatcher(descriptors(60, 32, rng, false), repeated, 2, "repeated rows");
  expect_as_bfmatcher(t, repeated, 3, "queries that are train rows");
  // Fewer train rows than neighbours asked for.
  expect_as_bfmatcher(descriptors(10, 32, rng, false), descriptors(1, 32, rng, false), 2, "one train row");
}

TEST(HammingKnn, GivesBFMatchersNeighboursOnOrbDescriptors) {
  std::mt19937 rng(5);
  cv::Mat a(256, 256, CV_8U), b;
  std::uniform_int_distribution<int> grey(0, 255);
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) a.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(grey(rng));
  cv::GaussianBlur(a, a, cv::Size(5, 5), 1.5);
  cv::warpAffine(a, b, cv::getRotationMatrix2D(cv::Point2f(128, 128), 12.0, 1.05), a.size());
  auto orb = cv::ORB::create(850);
  std::vector<cv::KeyPoint> ka, kb;
  cv::Mat da, db;
  orb->detectAndCompute(a, cv::noArray(), ka, da);
  orb->detectAndCompute(b, cv::noArray(), kb, db);
  ASSERT_GT(da.rows, 200);
  ASSERT_GT(db.rows, 200);
  expect_as_bfmatcher(da, db, 2, "ORB, a to b");
  expect_as_bfmatcher(db, da, 1, "ORB, b to a");
}

TEST(HammingKnn, PopcntAndPlainDistancesAgree) {
  std::mt19937 rng(3);
  const cv::Mat q = descriptors(30, 61, rng, false), t = descriptors(50, 61, rng, false);
  for (int i = 0; i < q.rows; ++i)
    for (int j = 0; j < t.rows; ++j) {
      const int plain = detail::hamming<false>(q.ptr<std::uint8_t>(i), t.ptr<std::uint8_t>(j), q.cols);
      EXPECT_EQ(plain, static_cast<int>(cv::norm(q.row(i), t.row(j), cv::NORM_HAMMING)));
    }
  std::vector<int> d1(2, INT_MAX), i1(2, -1), d2(2, INT_MAX), i2(2, -1);
  detail::nearest_rows<false>(q.ptr<std::uint8_t>(0), t, 2, d1.data(), i1.data());
#if defined(__x86_64__) && defined(__GNUC__)
  if (detail::has_popcnt()) {
    detail::nearest_rows_popcnt(q.ptr<std::uint8_t>(0), t, 2, d2.data(), i2.data());
    EXPECT_EQ(d1, d2);
    EXPECT_EQ(i1, i2);
  }
#endif
}

}  // namespace
}  // namespace qnav::matching
