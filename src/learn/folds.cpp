#include "learn/folds.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sharc::learn {

Folds contiguous_folds(std::size_t n, std::size_t k) {
  Folds folds(k);
  for (std::size_t j = 0; j < k; ++j)
    for (std::size_t i = j * n / k; i < (j + 1) * n / k; ++i) folds[j].push_back(i);
  return folds;
}

namespace {
std::vector<std::vector<std::size_t>> rows_by_class(const std::vector<int>& labels, std::size_t num_classes) {
  std::vector<std::vector<std::size_t>> by_class(num_classes);
  for (std::size_t i = 0; i < labels.size(); ++i) by_class[static_cast<std::size_t>(labels[i])].push_back(i);
  return by_class;
}
}  // namespace

Folds class_block_folds(const std::vector<int>& labels, std::size_t num_classes, std::size_t k) {
  Folds folds(k);
  for (const auto& rows : rows_by_class(labels, num_classes)) {
    const std::size_t n = rows.size();
    for (std::size_t j = 0; j < k; ++j)
      for (std::size_t i = j * n / k; i < (j + 1) * n / k; ++i) folds[j].push_back(rows[i]);
  }
  for (auto& f : folds) std::sort(f.begin(), f.end());
  return folds;
}

Folds user_folds(const std::vector<int>& users, std::size_t k) {
  std::vector<int> order;  // users by first appearance
  for (int u : users)
    if (std::find(order.begin(), order.end(), u) == order.end()) order.push_back(u);
  if (k == 0 || k > order.size())
    throw std::invalid_argument("user folds: " + std::to_string(k) + " folds for " + std::to_string(order.size()) +
                                " users (at least one user per fold)");
  Folds folds(k);
  const std::size_t n = order.size();
  for (std::size_t i = 0; i < users.size(); ++i) {
    const auto rank = static_cast<std::size_t>(std::find(order.begin(), order.end(), users[i]) - order.begin());
    for (std::size_t j = 0; j < k; ++j)
      if (rank >= j * n / k && rank < (j + 1) * n / k) folds[j].push_back(i);
  }
  return folds;
}

Split fold_split(const Folds& folds, std::size_t j) {
  Split s;
  s.test = folds[j];
  for (std::size_t m = 0; m < folds.size(); ++m)
    if (m != j) s.train.insert(s.train.end(), folds[m].begin(), folds[m].end());
  std::sort(s.train.begin(), s.train.end());
  std::sort(s.test.begin(), s.test.end());
  return s;
}

Split tail_split(const std::vector<int>& labels, std::size_t num_classes, double fraction) {
  Split s;
  for (const auto& rows : rows_by_class(labels, num_classes)) {
    // A class with a single row keeps it for training.
    const auto held = rows.size() < 2 ? std::size_t{0}
                                      : static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(rows.size())));
    const std::size_t cut = rows.size() - std::min(held, rows.size() - (rows.empty() ? 0 : 1));
    s.train.insert(s.train.end(), rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(cut));
    s.test.insert(s.test.end(), rows.begin() + static_cast<std::ptrdiff_t>(cut), rows.end());
  }
  std::sort(s.train.begin(), s.train.end());
  std::sort(s.test.begin(), s.test.end());
  return s;
}

}  // namespace sharc::learn
