#pragma once
/// @file material.h
/// Isotropic linear elastic material: energy density mu eps:eps + lambda/2 tr(eps)^2.
#include <string>

#include "hexmag/status.h"

namespace hexmag::fem {

struct Material {
  double E = 1.0;    ///< Young's modulus (any consistent unit)
  double nu = 0.3;   ///< Poisson's ratio, in (-1, 0.5)
  double rho = 1.0;  ///< mass density

  double lambda() const { return E * nu / ((1 + nu) * (1 - 2 * nu)); }
  double mu() const { return E / (2 * (1 + nu)); }
  /// ok, or an error naming the bad value
  Status validate() const;
};

}  // namespace hexmag::fem
