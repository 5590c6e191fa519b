// Files written atomically: to a temporary name beside the target, flushed,
// then renamed over it, so that a reader never sees half a file and a failed
// write leaves the old file intact.
#pragma once

#include <string>
#include <string_view>

namespace mechsynth::apps {

/// Throws std::runtime_error naming the path and the system's reason.
void writeFileAtomically(const std::string& path, std::string_view content);

}  // namespace mechsynth::apps
