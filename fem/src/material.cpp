#include "hexmag/fem/material.h"

#include <cmath>

namespace hexmag::fem {

Status Material::validate() const {
  if (!std::isfinite(E) || E <= 0) return Status::error("material: E must be positive and finite, got " + std::to_string(E));
  if (!std::isfinite(nu) || nu <= -1 || nu >= 0.5)
    return Status::error("material: nu must lie in (-1, 0.5), got " + std::to_string(nu));
  if (!std::isfinite(rho) || rho <= 0) return Status::error("material: rho must be positive and finite, got " + std::to_string(rho));
  return {};
}

}  // namespace hexmag::fem
