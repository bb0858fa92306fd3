// The homotopy h(w, S) of docs/mapping.md §5 (paper §2, Figures 3-4, Equation 4).
#pragma once

namespace homotex {

// Maps wall coordinate w in [0,1] and instance count S >= 0 to a pattern coordinate in [0,1].
// Level 0 (S <= 2): h = S min(w, 1-w). Level n >= 1 (2*3^(n-1) <= S <= 2*3^n): K = 2*3^(n-1)
// units, odd units run backwards, each carrying S/K in [1,3] instances at constant density.
// Properties: h(0,S) = h(1,S) = 0, h(w,S) = h(1-w,S), |dh/dw| = S between turning points, jointly
// continuous in (w, S). w outside [0,1] is clamped; S must be finite and >= 0.
double homotopy(double w, double S);

// The level n of S (0 for S <= 2) and its unit count K (1 for level 0, 2*3^(n-1) otherwise).
int homotopy_level(double S, double* units = nullptr);

}   // namespace homotex
