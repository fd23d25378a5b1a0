// Uses the installed lcv package: a ring buffer, the generator and a configuration schema.
// Exits 0 and prints "lcv consumer: ok" when everything behaves.
#include <cstdio>

#include "lcv/core/config.hpp"
#include "lcv/core/random.hpp"
#include "lcv/core/ring_buffer.hpp"

int main() {
  lcv::RingBuffer<int> ring;
  if (!ring.init(4).ok()) {
    return 1;
  }
  for (int i = 0; i < 10; ++i) {
    ring.push(i);
  }
  lcv::Pcg32 random(42, 54);
  int pairs_per_frame = 0;
  lcv::ConfigSchema schema;
  schema.add_integer("pairs_per_frame", &pairs_per_frame, 5, 1, 100, "K");
  const lcv::Status status = lcv::load_config_text("pairs_per_frame: 7\n", "inline", schema);
  const bool ok = status.ok() && pairs_per_frame == 7 && ring.oldest() == 6 &&
                  ring.overwritten_count() == 6 && random.next_u32() == 0xa15c02b7U;
  std::printf("lcv consumer: %s (K=%d, oldest=%d)\n", ok ? "ok" : "FAILED", pairs_per_frame,
              ring.oldest());
  return ok ? 0 : 1;
}
