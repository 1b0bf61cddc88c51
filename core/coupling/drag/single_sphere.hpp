#pragma once
// The single-sphere drag that several laws build on.
namespace demvof::coupling::drag {

/// Schiller & Naumann (1933): Cd Re / 24 = 1 + 0.15 Re^0.687 below Re = 1000, Newton's
/// Cd = 0.44 above (the two meet to 0.4 % there).
double schiller_naumann_factor(double re);

}  // namespace demvof::coupling::drag
