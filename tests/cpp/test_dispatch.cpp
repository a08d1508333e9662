// SPDX-License-Identifier: BSD-3-Clause
// Runtime order -> compile-time order (core/dispatch.hpp), order errors and memory limits.
#include <chrono>
#include <cstddef>
#include <limits>
#include <utility>

#include "test_utils.hpp"

namespace {

using namespace screwjet_test;
using screwjet::Chain;
using screwjet::Data;
using screwjet::kMaxOrder;
namespace si = screwjet::internal;

TEST(Dispatch, WithOrderPassesTheOrderAsACompileTimeConstant) {
  for (int k = 1; k <= kMaxOrder; ++k) {
    const int got = si::withOrder(k, [](auto c) {
      static_assert(decltype(c)::value >= 1 && decltype(c)::value <= kMaxOrder);
      return int(decltype(c)::value);
    });
    EXPECT_EQ(got, k);
    int calls = 0, seen = 0;
    si::withOrder(k, [&](auto c) {
      ++calls;
      seen = decltype(c)::value;
    });
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(seen, k);
  }
}

TEST(Dispatch, WithOrderRejectsOrdersOutOfRange) {
  auto f = [](auto c) { return int(decltype(c)::value); };
  EXPECT_INVALID_ARGUMENT(si::withOrder(0, f), "order: expected an int in 1..");
  EXPECT_INVALID_ARGUMENT(si::withOrder(-3, f), "got -3");
  EXPECT_INVALID_ARGUMENT(si::withOrder(kMaxOrder + 1, f), "(screwjet.MAX_ORDER), got ");
}

template <int... V>
void compareWithTemplated(const Chain& chain,
                          const Eigen::VectorXd& q,
                          Frame frame,
                          int body,
                          std::integer_sequence<int, V...>) {
  (
      [&] {
        constexpr int order = V + 1;
        Data templated(chain, kMaxOrder, frame, body);
        screwjet::computeScrewDerivatives<order>(chain, templated, q);
        Data runtime(chain, kMaxOrder, frame, body);
        screwjet::computeScrewDerivatives(chain, runtime, q, order);
        for (int u = 1; u <= kMaxOrder; ++u) {
          const auto& got = runtime.derivatives[std::size_t(u)];
          EXPECT_MATRIX_NEAR(got, templated.derivatives[std::size_t(u)], 0.0)
              << screwjet::frameName(frame) << " order " << order << " block " << u;
          // Orders above the requested one are never touched (Data starts zeroed).
          if (u > order) {
            EXPECT_MATRIX_NEAR(got, Mat6X::Zero(6, got.cols()), 0.0)
                << "order " << order << " block " << u;
          } else {
            EXPECT_GT(got.norm(), 0.0) << "order " << order << " block " << u;
          }
        }
      }(),
      ...);
}

// The runtime order reaches the instantiation of that order and of no other.
TEST(Dispatch, RuntimeOrderMatchesTemplatedCall) {
  const Chain chain = makeChain(randomChainSpec(4, 1));
  const Eigen::VectorXd q = randomConfiguration(4, 2);
  for (Frame frame : kFrames) {
    for (int body : {-1, 2}) {
      compareWithTemplated(chain, q, frame, body, std::make_integer_sequence<int, kMaxOrder>{});
    }
  }
}

TEST(Dispatch, OrderErrors) {
  const Chain chain = makeChain(randomChainSpec(3, 3));
  const Eigen::VectorXd q = randomConfiguration(3, 4);
  Data data(chain, 2);
  EXPECT_INVALID_ARGUMENT(screwjet::computeScrewDerivatives(chain, data, q, 0),
                          "order: expected an int in");
  EXPECT_INVALID_ARGUMENT(screwjet::computeScrewDerivatives(chain, data, q, -1),
                          "order: expected an int in");
  EXPECT_INVALID_ARGUMENT(screwjet::computeScrewDerivatives(chain, data, q, kMaxOrder + 1),
                          "order: expected an int in");
  EXPECT_INVALID_ARGUMENT(screwjet::computeScrewDerivatives(chain, data, q, 3),
                          "order 3 exceeds the max_order 2 this Data was built for");
  EXPECT_INVALID_ARGUMENT(screwjet::computeScrewDerivatives<3>(chain, data, q),
                          "exceeds the max_order 2");
  Data zero(chain, 0);
  EXPECT_INVALID_ARGUMENT(screwjet::computeScrewDerivatives(chain, zero, q, 1),
                          "exceeds the max_order 0");
  EXPECT_NO_THROW(screwjet::computeJointScrews(chain, zero, q));
  EXPECT_NO_THROW(screwjet::computeScrewDerivatives(chain, data, q, 2));

  EXPECT_INVALID_ARGUMENT(Data(chain, -1), "order: expected an int in 0..");
  EXPECT_INVALID_ARGUMENT(Data(chain, kMaxOrder + 1), "order: expected an int in 0..");
  EXPECT_NO_THROW(Data(chain, kMaxOrder));

  EXPECT_INVALID_ARGUMENT(screwjet::screwDerivatives(chain, q, 0), "order: expected an int in");
  EXPECT_INVALID_ARGUMENT(screwjet::screwDerivatives(chain, q, kMaxOrder + 1),
                          "order: expected an int in");

  EXPECT_INVALID_ARGUMENT(screwjet::denseScrewDerivative(data, 0),
                          "order: expected an int in 1..2, got");
  EXPECT_INVALID_ARGUMENT(screwjet::denseScrewDerivative(data, 3),
                          "order: expected an int in 1..2, got");

  // The size and values of q are checked before the order work.
  EXPECT_INVALID_ARGUMENT(
      screwjet::computeScrewDerivatives(chain, data, Eigen::VectorXd::Zero(2), 1),
      "q: expected 3 joint values");
  const Chain other = makeChain(randomChainSpec(5, 5));
  EXPECT_INVALID_ARGUMENT(
      screwjet::computeScrewDerivatives(other, data, Eigen::VectorXd::Zero(5), 1),
      "Data was built for a chain with 3 joints");
}

// ---------------------------------------------------------------------------------------------
// Memory limits: refused from the estimate, before any allocation
// ---------------------------------------------------------------------------------------------

TEST(Dispatch, WorkspaceMemoryLimit) {
  const Chain chain = makeChain(randomChainSpec(7, 6));
  for (Frame frame : kFrames) {
    const std::size_t bytes = Data::estimateBytes(7, 4, frame);
    // At least the derivative blocks themselves: 6 doubles per distinct entry.
    std::size_t blocks = 0;
    for (int v = 1; v <= 4; ++v)
      blocks += std::size_t(si::entryCount(7, v, frame)) * 6 * sizeof(double);
    EXPECT_GE(bytes, blocks);
    EXPECT_NO_THROW(Data(chain, 4, frame, -1, bytes));
    EXPECT_INVALID_ARGUMENT(Data(chain, 4, frame, -1, bytes - 1), "over the memory limit");
    EXPECT_INVALID_ARGUMENT(Data(chain, 4, frame, -1, 1000), "lower the order or raise the limit");
    // A body target needs less.
    EXPECT_LT(Data::estimateBytes(3, 4, frame), bytes);
    EXPECT_NO_THROW(Data(chain, 4, frame, 2, Data::estimateBytes(3, 4, frame)));
  }
}

TEST(Dispatch, HugeWorkspaceIsRefusedImmediately) {
  const Chain chain = makeChain(randomChainSpec(30, 7));
  for (Frame frame : kFrames) {
    // n = 30, order 8: C(37, 9) = 124403620 spatial entries, about 7 GB.
    EXPECT_GT(Data::estimateBytes(30, 8, frame), screwjet::kDefaultMemoryLimit);
    const auto start = std::chrono::steady_clock::now();
    EXPECT_INVALID_ARGUMENT(Data(chain, 8, frame), "over the memory limit");
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(seconds, 0.5) << "the refusal must come from the estimate, not from allocating";
  }
  // Saturating estimates never overflow into a small number.
  EXPECT_EQ(Data::estimateBytes(100000, kMaxOrder, Frame::Hybrid),
            std::numeric_limits<std::size_t>::max());
  const Chain long_chain = makeChain(randomChainSpec(2000, 8));
  EXPECT_EQ(Data::estimateBytes(2000, kMaxOrder, Frame::Hybrid),
            std::numeric_limits<std::size_t>::max());
  EXPECT_INVALID_ARGUMENT(
      Data(long_chain, kMaxOrder, Frame::Hybrid, -1, std::numeric_limits<std::size_t>::max() - 1),
      "memory limit");
}

TEST(Dispatch, DenseMemoryLimit) {
  // 6 n^(v+1) scalars: n = 30, v = 4 is 145.8 million doubles.
  EXPECT_EQ(screwjet::denseScalarCount(30, 4), std::size_t(6) * 30 * 30 * 30 * 30 * 30);
  EXPECT_EQ(screwjet::denseScalarCount(3, 2), 162u);
  EXPECT_EQ(screwjet::denseScalarCount(100000, kMaxOrder), std::numeric_limits<std::size_t>::max());

  const Chain big = makeChain(randomChainSpec(30, 8));
  Data data(big, 4);
  screwjet::computeScrewDerivatives(big, data, randomConfiguration(30, 9), 4);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_INVALID_ARGUMENT(screwjet::denseScrewDerivative(data, 4, std::size_t(1) << 20),
                          "use the compact values/index form or raise the limit");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.5);

  const Chain small = makeChain(randomChainSpec(3, 10));
  Data d3(small, 2);
  screwjet::computeScrewDerivatives(small, d3, randomConfiguration(3, 11), 2);
  const std::size_t exact = screwjet::denseScalarCount(3, 2) * sizeof(double);
  EXPECT_EQ(screwjet::denseScrewDerivative(d3, 2, exact).size(), 162u);
  EXPECT_INVALID_ARGUMENT(screwjet::denseScrewDerivative(d3, 2, exact - 1), "over the limit");
}

}  // namespace
