#pragma once
/// @file tet_deform.h
/// Moving a tet mesh's interior with its boundary (paper section 3.2, last step): a harmonic
/// extension of the boundary positions.  What it inverts is untangled by untangle.h.
#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag {

/// Harmonic extension: the rows of V at and after `fixed` (the interior vertices) become the
/// discrete harmonic interpolant of rows 0..fixed-1 (the boundary), with the linear finite-element
/// Laplacian of the *original* tet mesh (sum over tets of vol * grad phi_i . grad phi_j).  It
/// reproduces any affine map of the boundary exactly.  Floater & Kosinka 2010 compare it with
/// mean value coordinates; the paper found either smoother than volumetric ARAP.
/// @param[in]     original  #TV x 3, #T x 4 positively oriented tets
/// @param[in]     fixed     number of leading vertices whose positions are given
/// @param[in,out] V         #TV x 3: rows < fixed are read, the others written
/// @return error if an interior vertex is not connected to the boundary (singular system)
Status harmonic_interior(const TetMesh& original, Eigen::Index fixed, Eigen::MatrixX3d& V);

}  // namespace hexmag
