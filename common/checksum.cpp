#include "mechsynth/common/checksum.hpp"

#include <cstdio>
#include <new>

#include <xxhash.h>

namespace mechsynth::common {

namespace {
std::string hex16(XXH64_hash_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}
}  // namespace

uint64_t xxh3(std::string_view bytes) { return XXH3_64bits(bytes.data(), bytes.size()); }

std::string xxh3Hex(std::string_view bytes) { return hex16(xxh3(bytes)); }

struct Xxh3Stream::State {
  XXH3_state_t* s = XXH3_createState();
  ~State() { XXH3_freeState(s); }
};

Xxh3Stream::Xxh3Stream() : state_(std::make_unique<State>()) {
  if (!state_->s || XXH3_64bits_reset(state_->s) != XXH_OK) throw std::bad_alloc();
}

Xxh3Stream::~Xxh3Stream() = default;

void Xxh3Stream::update(const void* data, size_t bytes) { XXH3_64bits_update(state_->s, data, bytes); }

std::string Xxh3Stream::hex() const { return hex16(XXH3_64bits_digest(state_->s)); }

}  // namespace mechsynth::common
