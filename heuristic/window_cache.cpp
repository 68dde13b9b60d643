#include "heuristic/window_cache.hpp"

#include <utility>

namespace multigoal {

const WindowCache::Window* WindowCache::find(const std::vector<int>& key) const {
  auto it = windows_.find(key);
  if (it == windows_.end()) {
    ++misses_;
    return nullptr;
  }
  ++hits_;
  return &it->second;
}

void WindowCache::keep(std::vector<int> key, Window window) {
  if (windows_.size() >= capacity_) windows_.clear();
  windows_.emplace(std::move(key), window);
}

}  // namespace multigoal
