#pragma once
/// @file
/// Units: darwin computes in SI (metres, radians, seconds; REP-103 frames);
/// degrees and millimetres exist only at the text edges (the PMP RPC, the
/// console, files written for people). Multiply to convert into SI
/// (`30 * deg`, `12 * mm`), divide to convert out (`q / deg`).

namespace darwin::io {

constexpr double pi = 3.14159265358979323846;
constexpr double deg = pi / 180.0; ///< one degree in radians
constexpr double mm = 1e-3;        ///< one millimetre in metres

} // namespace darwin::io
