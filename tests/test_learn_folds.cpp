// Blocked folds are contiguous and disjoint and cover every row.
#include "learn/folds.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

using namespace sharc::learn;

namespace {
void expect_partition(const Folds& folds, std::size_t n) {
  std::vector<std::size_t> all;
  for (const auto& f : folds) all.insert(all.end(), f.begin(), f.end());
  std::sort(all.begin(), all.end());
  std::vector<std::size_t> expected(n);
  std::iota(expected.begin(), expected.end(), std::size_t{0});
  EXPECT_EQ(all, expected) << "folds must be disjoint and cover every row";
}
bool contiguous(const std::vector<std::size_t>& rows) {
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i] != rows[i - 1] + 1) return false;
  return true;
}
}  // namespace

TEST(LearnFolds, ContiguousFoldsAreContiguousDisjointAndBalanced) {
  for (std::size_t n : {10u, 17u, 1000u}) {
    for (std::size_t k : {2u, 3u, 5u}) {
      const Folds f = contiguous_folds(n, k);
      ASSERT_EQ(f.size(), k);
      expect_partition(f, n);
      for (const auto& fold : f) {
        EXPECT_TRUE(contiguous(fold));
        EXPECT_NEAR(static_cast<double>(fold.size()), static_cast<double>(n) / static_cast<double>(k), 1.0);
      }
      for (std::size_t j = 1; j < k; ++j) EXPECT_EQ(f[j].front(), f[j - 1].back() + 1);
    }
  }
}

TEST(LearnFolds, ClassBlocksHoldEveryClassAsOneStretchPerFold) {
  // One block per class, as in the lab recordings: 30 x class 0, 20 x class 1, 50 x class 2.
  std::vector<int> y;
  y.insert(y.end(), 30, 0);
  y.insert(y.end(), 20, 1);
  y.insert(y.end(), 50, 2);
  const Folds f = class_block_folds(y, 3, 5);
  expect_partition(f, y.size());
  for (const auto& fold : f) {
    for (int c = 0; c < 3; ++c) {
      std::vector<std::size_t> rows;
      for (auto i : fold)
        if (y[i] == c) rows.push_back(i);
      EXPECT_FALSE(rows.empty()) << "every fold holds every class";
      EXPECT_TRUE(contiguous(rows)) << "a fold's rows of one class are one stretch of the file";
    }
  }
  // Fold 0 takes the first fifth of each class.
  EXPECT_EQ(f[0], (std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 30, 31, 32, 33, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59}));
}

TEST(LearnFolds, ClassBlocksOfInterleavedDataAreContiguousWithinEachClass) {
  // Classes interleaved in episodes (as the generator writes them): within a class's own sequence
  // each fold is one unbroken stretch.
  std::vector<int> y;
  for (int episode = 0; episode < 40; ++episode) y.insert(y.end(), 7, episode % 4);
  const Folds f = class_block_folds(y, 4, 4);
  expect_partition(f, y.size());
  for (int c = 0; c < 4; ++c) {
    std::vector<std::size_t> order;  // rank of each row within its class
    for (std::size_t i = 0; i < y.size(); ++i)
      if (y[i] == c) order.push_back(i);
    for (const auto& fold : f) {
      std::vector<std::size_t> ranks;
      for (auto i : fold)
        if (y[i] == c) ranks.push_back(static_cast<std::size_t>(std::find(order.begin(), order.end(), i) - order.begin()));
      EXPECT_TRUE(contiguous(ranks));
    }
  }
}

TEST(LearnFolds, FoldSplitAndTailSplit) {
  const Folds f = contiguous_folds(10, 5);
  const Split s = fold_split(f, 2);
  EXPECT_EQ(s.test, (std::vector<std::size_t>{4, 5}));
  EXPECT_EQ(s.train, (std::vector<std::size_t>{0, 1, 2, 3, 6, 7, 8, 9}));

  const std::vector<int> y{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2};
  const Split v = tail_split(y, 3, 0.2);
  // Last 2 of class 0, last 1 of class 1 (ceil 0.8), the single row of class 2 stays in training.
  EXPECT_EQ(v.test, (std::vector<std::size_t>{8, 9, 13}));
  EXPECT_EQ(v.train.size(), 12u);
}

TEST(LearnFolds, UserFoldsHoldOutWholeUsersInFileOrder) {
  // Users 7, 3, 9, 4 and 5 (first appearance order), 10 rows each, user 3's rows in two stretches.
  std::vector<int> users;
  users.insert(users.end(), 10, 7);
  users.insert(users.end(), 5, 3);
  users.insert(users.end(), 10, 9);
  users.insert(users.end(), 5, 3);
  users.insert(users.end(), 10, 4);
  users.insert(users.end(), 10, 5);
  const Folds f = user_folds(users, 2);
  expect_partition(f, users.size());
  // 5 users into 2 groups: ranks [0, 2) and [2, 5): users 7 and 3, then 9, 4 and 5.
  std::vector<std::size_t> first;
  for (std::size_t i = 0; i < 10; ++i) first.push_back(i);
  for (std::size_t i = 10; i < 15; ++i) first.push_back(i);
  for (std::size_t i = 25; i < 30; ++i) first.push_back(i);
  EXPECT_EQ(f[0], first) << "every row of users 7 and 3, in file order";
  for (auto i : f[1]) EXPECT_TRUE(users[i] == 9 || users[i] == 4 || users[i] == 5) << i;
  EXPECT_THROW((void)user_folds(users, 6), std::invalid_argument) << "5 users cannot fill 6 folds";
  // No user on both sides of any split.
  for (std::size_t j = 0; j < f.size(); ++j) {
    const Split s = fold_split(f, j);
    for (auto a : s.test)
      for (auto b : s.train) ASSERT_NE(users[a], users[b]);
  }
}
