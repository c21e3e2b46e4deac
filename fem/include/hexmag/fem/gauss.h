#pragma once
/// @file gauss.h
/// Gauss-Legendre quadrature on [-1, 1], computed by Newton's method on the Legendre polynomial
/// (Golub & Welsch 1969 give the same nodes); exact for polynomials of degree 2n - 1.
#include <vector>

namespace hexmag::fem {

struct GaussRule {
  std::vector<double> points;   ///< n nodes in (-1, 1), increasing
  std::vector<double> weights;  ///< n positive weights summing to 2
};

/// The n-point rule, 1 <= n <= 64.  Nodes and weights to about 1e-15.
GaussRule gauss_legendre(int n);

}  // namespace hexmag::fem
