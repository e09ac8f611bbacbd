// Links the installed canopy library and evaluates a polynomial segment.
#include <cstdio>

#include "canopy/core/polynomial.hpp"

int main() {
  canopy::PolySegment s(2, 3, 1.0);
  s.coeff(0, 2) = 1.0;
  const double x = s.eval(0, 0, 0.5);
  std::printf("canopy consumer: x(0.5) = %g\n", x);
  return x == 0.25 ? 0 : 1;
}
