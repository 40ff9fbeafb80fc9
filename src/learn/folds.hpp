#pragma once
//! Train/test splits by contiguous blocks. Dataset rows are time series (one control cycle each), so a
//! random split puts near-identical neighbours on both sides and overstates accuracy; blocks leak only
//! at their boundaries.

#include <cstddef>
#include <vector>

namespace sharc::learn {

//! Row indices of each fold.
using Folds = std::vector<std::vector<std::size_t>>;

struct Split {
  std::vector<std::size_t> train;  //!< ascending
  std::vector<std::size_t> test;   //!< ascending
};

//! `k` contiguous blocks of rows 0..n-1: fold j is [floor(j n / k), floor((j + 1) n / k)).
[[nodiscard]] Folds contiguous_folds(std::size_t n, std::size_t k);

//! Contiguous blocks per class: each class's rows, in file order, are cut into `k` contiguous chunks
//! and fold j is chunk j of every class. Every fold then holds every class (when it has >= k rows),
//! and a fold's rows of one class are one unbroken stretch of that class's recording. For a file with
//! one block per class (the lab recordings) the chunks are contiguous in the file too.
[[nodiscard]] Folds class_block_folds(const std::vector<int>& labels, std::size_t num_classes, std::size_t k);

//! Folds by user: the users, in order of their first row, cut into `k` contiguous groups; fold j is every
//! row of group j, in file order. A held-out fold is then whole sessions of operators the model never
//! saw, streamed as they were recorded (their own changes of intention, no joins). Needs k <= the
//! number of users.
[[nodiscard]] Folds user_folds(const std::vector<int>& users, std::size_t k);

//! Fold `j` as test set, the others as training set.
[[nodiscard]] Split fold_split(const Folds& folds, std::size_t j);

//! Validation split: the last `fraction` of each class's rows (in file order) is held out.
[[nodiscard]] Split tail_split(const std::vector<int>& labels, std::size_t num_classes, double fraction);

}  // namespace sharc::learn
