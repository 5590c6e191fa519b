// Random parameterised linkages, written as linkage files, for tests that
// claim something of every model: four-bars, Watt and Stephenson six-bars and
// Jansen-like chains, slotted levers (a crank's pin in a slot: the
// pin-in-slot joint) and geared five-bars (two cranks coupled by a gear
// pair of a random ratio), kinematic and crank-driven, and open and closed chains
// swinging under gravity (dynamic). Each numeric quantity (ground pivots,
// crank pins, dyad lengths, coupler-point offsets and angles) becomes a
// parameter by chance; points are built with intersect (both sides), polar,
// atan2, hypot and dist; lengths in mm or m, angles in deg or rad.
#pragma once

#include <cstdint>
#include <string>

namespace mechsynth::test {

enum class LinkageFamily {
  FourBar, WattSixBar, StephensonSixBar, JansenChain, SwingingFourBar, DoublePendulum, SlottedLever, GearedFiveBar
};
inline constexpr LinkageFamily kLinkageFamilies[] = {
    LinkageFamily::FourBar,         LinkageFamily::WattSixBar,      LinkageFamily::StephensonSixBar,
    LinkageFamily::JansenChain,     LinkageFamily::SwingingFourBar, LinkageFamily::DoublePendulum,
    LinkageFamily::SlottedLever,    LinkageFamily::GearedFiveBar};

const char* familyName(LinkageFamily f);

/// A linkage file of the family, drawn with the seed. Not every draw can be
/// simulated (a dyad may meet a dead centre within the span): callers draw
/// again with another seed.
std::string randomLinkage(LinkageFamily family, std::uint64_t seed);

}  // namespace mechsynth::test
