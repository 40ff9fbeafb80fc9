// Placeholder until the MuJoCo closed-loop benchmark lands.
#include "bench_registry.hpp"

namespace sharc::bench {
void register_closed_loop() {}
}  // namespace sharc::bench
