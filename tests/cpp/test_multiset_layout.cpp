// SPDX-License-Identifier: BSD-3-Clause
// Multiset combinatorics and the compact layout (core/multiset.hpp, derivativeIndex).
#include <algorithm>
#include <cstdint>
#include <limits>
#include <set>
#include <vector>

#include "test_utils.hpp"

namespace {

using namespace screwjet_test;
namespace si = screwjet::internal;

constexpr std::int64_t kInt64Max = std::numeric_limits<std::int64_t>::max();

TEST(Multiset, Binomials) {
  EXPECT_EQ(si::binomial(0, 0), 1);
  EXPECT_EQ(si::binomial(5, 2), 10);
  EXPECT_EQ(si::binomial(10, 5), 252);
  EXPECT_EQ(si::binomial(33, 5), 237336);
  EXPECT_EQ(si::binomial(3, 5), 0);
  EXPECT_EQ(si::binomial(4, -1), 0);
  EXPECT_EQ(si::binomial(60, 30), 118264581564861424LL);
  EXPECT_EQ(si::binomial(200, 100), kInt64Max);  // saturates instead of overflowing
  // Pascal's rule on a table
  const si::BinomialTable C(40, 10);
  for (int a = 1; a < 40; ++a) {
    for (int b = 1; b <= 10; ++b) {
      EXPECT_EQ(C(a, b), C(a - 1, b - 1) + C(a - 1, b)) << a << " " << b;
      EXPECT_EQ(C(a, b), si::binomial(a, b));
    }
  }
}

TEST(Multiset, MultisetCounts) {
  EXPECT_EQ(si::multisetCount(5, 0), 1);
  EXPECT_EQ(si::multisetCount(0, 3), 0);
  for (int k = 1; k <= 6; ++k) {
    for (int v = 1; v <= 5; ++v) {
      EXPECT_EQ(si::multisetCount(k, v), std::int64_t(allMultisets(v, 0, k - 1).size()));
    }
  }
}

// MATH.md §4: C(n + v - 1, v + 1) for spatial and body; n C(n + v - 1, v) for hybrid.
TEST(Multiset, EntryCounts) {
  const std::int64_t n7[] = {21, 56, 126, 252};
  for (int v = 1; v <= 4; ++v) {
    EXPECT_EQ(si::entryCount(7, v, Frame::Spatial), n7[v - 1]);
    EXPECT_EQ(si::entryCount(7, v, Frame::Body), n7[v - 1]);
    EXPECT_EQ(si::entryCount(7, v, Frame::Hybrid), 7 * si::binomial(7 + v - 1, v));
  }
  EXPECT_EQ(si::entryCount(30, 4, Frame::Spatial), 237336);
  EXPECT_EQ(si::entryCount(30, 4, Frame::Body), 237336);
  EXPECT_EQ(si::entryCount(30, 4, Frame::Hybrid), 30 * 40920);
  EXPECT_EQ(si::entryCount(7, 0, Frame::Spatial), 7);
  EXPECT_EQ(si::entryCount(1, 3, Frame::Spatial), 0);
  EXPECT_EQ(si::entryCount(1, 3, Frame::Hybrid), 1);
  EXPECT_EQ(si::entryCount(100000, 16, Frame::Hybrid), kInt64Max);  // saturates
  // Against brute force: count the (i; b) in the pattern.
  for (Frame frame : kFrames) {
    for (int n = 1; n <= 6; ++n) {
      for (int v = 1; v <= 4; ++v) {
        std::int64_t count = 0;
        for (int i = 0; i < n; ++i)
          for (const auto& b : allMultisets(v, 0, n - 1)) count += inPattern(frame, n, i, b);
        EXPECT_EQ(si::entryCount(n, v, frame), count)
            << screwjet::frameName(frame) << " n=" << n << " v=" << v;
      }
    }
  }
}

// nextColex enumerates every sorted multiset of [lo, hi] once, in colex order, and colexRank
// is its position: a bijection onto 0..C(k + v - 1, v) - 1.
TEST(Multiset, ColexRankAndNextColexAreABijection) {
  const si::BinomialTable C(30, 9);
  for (int lo = 0; lo <= 3; ++lo) {
    for (int hi = lo; hi <= lo + 5; ++hi) {
      for (int v = 1; v <= 6; ++v) {
        std::vector<std::vector<int>> expected = allMultisets(v, lo, hi);
        std::sort(expected.begin(), expected.end(), colexLess);
        std::vector<int> b(std::size_t(v), lo);
        std::int64_t rank = 0;
        do {
          ASSERT_LT(std::size_t(rank), expected.size());
          EXPECT_EQ(b, expected[std::size_t(rank)]) << "lo=" << lo << " hi=" << hi << " v=" << v;
          EXPECT_EQ(si::colexRank(b.data(), v, lo, C), rank);
          ++rank;
        } while (si::nextColex(b.data(), v, lo, hi));
        EXPECT_EQ(rank, si::multisetCount(hi - lo + 1, v));
      }
    }
  }
}

// nextLex / lexRank: the lexicographic enumeration of the spatial blocks.
TEST(Multiset, LexRankAndNextLexAreABijection) {
  const si::BinomialTable C(30, 9);
  for (int hi = 0; hi <= 6; ++hi) {
    for (int v = 1; v <= 6; ++v) {
      for (int lo : {0, std::min(2, hi)}) {
        const std::vector<std::vector<int>> expected = allMultisets(v, lo, hi);  // lex order
        std::vector<int> b(std::size_t(v), lo);
        std::size_t position = 0;
        do {
          ASSERT_LT(position, expected.size());
          EXPECT_EQ(b, expected[position]) << "lo=" << lo << " hi=" << hi << " v=" << v;
          if (lo == 0) {
            EXPECT_EQ(si::lexRank(b.data(), v, hi, C), std::int64_t(position));
          }
          ++position;
        } while (si::nextLex(b.data(), v, hi));
        EXPECT_EQ(position, expected.size());
      }
    }
  }
}

TEST(Multiset, ColexPrefixProperty) {
  // Multisets drawn from {0..i-1} come first: their ranks are 0..C(i + v - 1, v) - 1.
  const si::BinomialTable C(30, 9);
  for (int v = 1; v <= 5; ++v) {
    for (int i = 1; i <= 6; ++i) {
      std::int64_t max_rank = -1;
      for (const auto& b : allMultisets(v, 0, i - 1)) {
        max_rank = std::max(max_rank, si::colexRank(b.data(), v, 0, C));
      }
      EXPECT_EQ(max_rank + 1, si::multisetCount(i, v));
    }
  }
}

TEST(Multiset, ColumnRangesAndOffsets) {
  int lo = -1, hi = -1;
  si::columnRange(Frame::Spatial, 5, 3, lo, hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 2);
  si::columnRange(Frame::Body, 5, 3, lo, hi);
  EXPECT_EQ(lo, 4);
  EXPECT_EQ(hi, 4);
  si::columnRange(Frame::Hybrid, 5, 3, lo, hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 4);
  for (Frame frame : kFrames) {
    for (int v = 0; v <= 4; ++v) {
      const auto off = si::columnOffsets(frame, 6, v);
      ASSERT_EQ(off.size(), 7u);
      EXPECT_EQ(off[0], 0);
      EXPECT_EQ(off[6], si::entryCount(6, v, frame));
      if (v == 0) continue;
      const screwjet::DerivativeIndex index = screwjet::derivativeIndex(frame, 6, v);
      for (Eigen::Index c = 0; c < index.rows(); ++c) {
        const auto i = std::size_t(index(c, 0));
        EXPECT_GE(c, off[i]);
        EXPECT_LT(c, off[i + 1]);
      }
    }
  }
}

// Rows (i, b_1..b_v): b sorted, in the frame's pattern, every pattern entry exactly once, and
// in canonical order (i ascending, then b in lex order (spatial) or colex order (body, hybrid)).
TEST(Multiset, DerivativeIndexIsCanonical) {
  for (Frame frame : kFrames) {
    for (int n = 1; n <= 6; ++n) {
      for (int v = 1; v <= 5; ++v) {
        const screwjet::DerivativeIndex index = screwjet::derivativeIndex(frame, n, v);
        ASSERT_EQ(index.cols(), v + 1);
        ASSERT_EQ(index.rows(), si::entryCount(n, v, frame));
        std::vector<std::vector<int>> rows;
        for (Eigen::Index c = 0; c < index.rows(); ++c) {
          std::vector<int> b;
          for (int k = 1; k <= v; ++k) b.push_back(int(index(c, k)));
          const int i = int(index(c, 0));
          EXPECT_TRUE(std::is_sorted(b.begin(), b.end()));
          EXPECT_TRUE(inPattern(frame, n, i, b)) << "row " << c;
          std::vector<int> row{i};
          row.insert(row.end(), b.begin(), b.end());
          rows.push_back(row);
        }
        for (std::size_t c = 1; c < rows.size(); ++c) {
          const std::vector<int> b0(rows[c - 1].begin() + 1, rows[c - 1].end());
          const std::vector<int> b1(rows[c].begin() + 1, rows[c].end());
          const bool ordered = rows[c - 1][0] < rows[c][0]
                               || (rows[c - 1][0] == rows[c][0] && canonicalLess(frame, b0, b1));
          EXPECT_TRUE(ordered) << screwjet::frameName(frame) << " n=" << n << " v=" << v << " rows "
                               << c - 1 << ", " << c;
        }
        // complete: every pattern entry occurs (sizes already equal and rows are distinct)
        const std::set<std::vector<int>> distinct(rows.begin(), rows.end());
        EXPECT_EQ(distinct.size(), rows.size());
      }
    }
  }
  EXPECT_INVALID_ARGUMENT(screwjet::derivativeIndex(Frame::Spatial, 3, 0),
                          "order: expected an int in 1..");
  EXPECT_INVALID_ARGUMENT(screwjet::derivativeIndex(Frame::Spatial, 3, screwjet::kMaxOrder + 1),
                          "order: expected an int in 1..");
}

TEST(Multiset, ForEachEntryMatchesDerivativeIndex) {
  for (Frame frame : kFrames) {
    const screwjet::DerivativeIndex index = screwjet::derivativeIndex(frame, 5, 3);
    std::int64_t expected_column = 0;
    si::forEachEntry(frame, 5, 3, [&](int i, const int* b, std::int64_t c) {
      EXPECT_EQ(c, expected_column++);
      EXPECT_EQ(index(c, 0), i);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(index(c, k + 1), b[k]);
    });
    EXPECT_EQ(expected_column, index.rows());
  }
}

// Order-v column c is one bracket of order-(v-1) column parent(c) with the screw of joint
// joint(c): spatial peels the smallest index (the parent is b minus b_1), body the largest (b
// minus b_v). The runs tile the block in order and step through contiguous parents.
TEST(Multiset, ParentTables) {
  for (Frame frame : {Frame::Spatial, Frame::Body}) {
    for (int n = 1; n <= 7; ++n) {
      for (int v = 1; v <= 5; ++v) {
        const si::OrderLayout L = si::buildLayout(frame, n, v);
        EXPECT_EQ(L.order, v);
        ASSERT_EQ(L.size, si::entryCount(n, v, frame));
        std::int64_t next_child = 0;
        for (const si::Run& run : L.runs) {
          EXPECT_EQ(run.child, next_child);
          EXPECT_GT(run.length, 0);
          next_child += run.length;
        }
        EXPECT_EQ(next_child, L.size);
        const auto parents = si::entryParents(L);
        ASSERT_EQ(std::int64_t(parents.size()), L.size);
        const screwjet::DerivativeIndex child = screwjet::derivativeIndex(frame, n, v);
        const screwjet::DerivativeIndex parent =
            v > 1 ? screwjet::derivativeIndex(frame, n, v - 1) : screwjet::DerivativeIndex();
        for (Eigen::Index c = 0; c < child.rows(); ++c) {
          const int i = int(child(c, 0));
          std::vector<int> b;
          for (int k = 1; k <= v; ++k) b.push_back(int(child(c, k)));
          const int peeled = frame == Frame::Spatial ? b.front() : b.back();
          const auto [p, joint] = parents[std::size_t(c)];
          EXPECT_EQ(joint, peeled) << "column " << c;
          if (frame == Frame::Spatial) {
            b.erase(b.begin());
          } else {
            b.pop_back();
          }
          if (v == 1) {
            EXPECT_EQ(p, i);  // the joint screw itself
            continue;
          }
          ASSERT_GE(p, 0);
          ASSERT_LT(p, parent.rows());
          EXPECT_EQ(parent(p, 0), i);
          for (int k = 0; k < v - 1; ++k) EXPECT_EQ(parent(p, k + 1), b[std::size_t(k)]);
        }
      }
    }
  }
}

// Data's tables are the ones for its active joints (spatial tables for the hybrid frame).
TEST(Multiset, DataUsesTheLayoutOfItsActiveJoints) {
  const screwjet::Chain chain = makeChain(randomChainSpec(6, 1));
  for (Frame frame : kFrames) {
    for (int body : {-1, 0, 3}) {
      const screwjet::Data data(chain, 4, frame, body);
      const int active = body < 0 ? 6 : body + 1;
      EXPECT_EQ(data.active_joints, active);
      const Frame table_frame = frame == Frame::Hybrid ? Frame::Spatial : frame;
      for (int v = 1; v <= 4; ++v) {
        EXPECT_EQ(data.derivatives[std::size_t(v)].cols(), si::entryCount(active, v, frame));
        EXPECT_EQ(data.entries(v), si::entryCount(active, v, frame));
        EXPECT_EQ(si::entryParents(data.layouts[std::size_t(v)]),
                  si::entryParents(si::buildLayout(table_frame, active, v)));
        if (frame == Frame::Hybrid) {
          EXPECT_EQ(data.spatial_derivatives[std::size_t(v)].cols(),
                    si::entryCount(active, v, Frame::Spatial));
          EXPECT_EQ(data.point_derivatives[std::size_t(v)].cols(), si::multisetCount(active, v));
        }
      }
    }
  }
}

}  // namespace
