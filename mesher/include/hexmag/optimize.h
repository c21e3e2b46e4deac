#pragma once
/// @file optimize.h
/// Untangling and quality optimization of a hex mesh in the original space (paper section 3.5),
/// with the surface vertices sliding on the input surface.  The optimizer is the corner-Jacobian
/// energy of untangle.h (Garanzha et al. 2021) minimized by L-BFGS, not Laplacian smoothing.
#include <functional>
#include <vector>

#include "hexmag/features.h"
#include "hexmag/status.h"
#include "hexmag/types.h"
#include "hexmag/untangle.h"

namespace hexmag {

/// The worst-first vertex search (raise_worst_hexes).  The first phase stops at 0.5, the second
/// reaches the hexes under 0.9: the first phase raised the knot's and the bear's minimum to 0.6,
/// far over issue 5's 0.3, and cost averages that the wider second phase wins back (`hexmag mesh`
/// at 10,000 hexes, below / mean_sweeps / mean_below 0.6 / 3 / 0.8 against these: knot 0.600 /
/// 0.848 against 0.501 / 0.850, bear 0.600 / 0.886 against 0.501 / 0.889, anchor 0.361 / 0.857
/// against 0.368 / 0.865; bench/README.md, session 21).
struct WorstParams {
  int sweeps = 10;          ///< of the first phase, at most; 0: no search
  double below = 0.5;       ///< the hexes whose vertices' least scaled Jacobian the first phase raises
  int mean_sweeps = 10;     ///< of the second phase, at most
  double mean_below = 0.9;  ///< the hexes whose vertices' mean scaled Jacobian the second phase raises
};

struct OptimizeParams {
  /// A hex whose scaled Jacobian is at most this counts as inverted: the rounds, the rescue and
  /// the final verdict treat a flat hex as they treat an inverted one.  With 0, anchor
  /// (`hexmag mesh anchor.off --max-scale 2`) came out "valid" at 0.000 / 0.841 with one hex
  /// flat; counted as inverted, it is untangled: 0.369 / 0.864.
  double flat = 1e-3;
  /// Rounds of sliding: all vertices move, the surface ones in the tangent plane at their
  /// closest surface point; then those are projected back onto the surface.
  int slide_rounds = 3;
  /// Surface fitting during the sliding rounds: each surface vertex is pulled (a penalty of
  /// fit_weight * h * |x - target|^2, h its elements' size, so it scales like the shape energy)
  /// towards its closest surface point, and further towards the surface samples the hex boundary
  /// misses by more than fit_reach * h for which it is the nearest boundary vertex: tips and
  /// thin parts the padding did not reach.  0 turns the pull off (pure sliding).
  double fit_weight = 0.0;
  double fit_reach = 0.05;
  double crease_angle_deg = kCreaseAngleDeg;  ///< dihedral angle above which a surface edge is a crease
  /// Give up (an error) when, after the first sliding round, more than this fraction of the
  /// elements inverted at the start (and at least 20) are still inverted; 0: never.  On the
  /// public models the attempts that end valid keep at most 30% after that round (anchor: 37 of
  /// 125; bunny00: 2 of 108), elephant's hopeless one 79% (287 of 362, then 60 s for nothing).
  /// Anchor's failing first attempt keeps 28% (36 of 129), so no fraction tells it apart.
  /// The second round tells it: the attempt is also given up when that round leaves more than
  /// twice rescue_max_inverted inverted and more than this fraction of those the first left.
  /// Counts after rounds 1, 2 and 3 (`hexmag mesh`, magnified space, session 17): anchor's
  /// failing attempt 36, 27, 27 (then 19 after the unprojected untangling, 13 s later); its
  /// valid one 24, 11, 5; bunny00 2, 1, 0; elephant's valid attempt 2, 0, 0; fandisk 6, 0, 0.
  double give_up_fraction = 0;
  /// Polishing, once the mesh is valid: this many short sliding rounds (`polish`: one eps step
  /// of few iterations, so the surface vertices stay near the surface), each followed by the
  /// projection and a guard: the hexes left under guard_quality and worse than at the round's
  /// start get their vertices back from the start of the round, so no round makes the worst
  /// hex worse than min(its quality, guard_quality).  0: no polishing.
  int polish_rounds = 0;
  double guard_quality = 0.3;
  UntangleOptions polish = shape_options(UntangleOptions{}.theta, 1, 50);
  UntangleOptions untangle = shape_options(UntangleOptions{}.theta, 8, 100);  // go on improving the shapes
  /// Last, the worst hexes vertex by vertex (raise_worst_hexes); off here, on in `hexmag mesh`
  /// (--worst-sweeps).  It raises the minimum, but the vertices it moves one at a time make the
  /// shapes vary less smoothly, which the recovery-based error estimate of `adapt` punishes:
  /// the plate's first adaptive mesh with floating planes went from 0.021 to 0.051.
  WorstParams worst = WorstParams{0};
  /// When 1 to rescue_max_inverted hexes stay inverted through the last untangling (the one
  /// whose surface vertices slide without projection), that untangling is tried again after the
  /// first phase of raise_worst_hexes on the hexes under `below` (the surface vertices it moves
  /// projected back): up to rescue_rounds rounds of search and untangling, while each leaves
  /// fewer inverted than the one before (the first: than the untangling; a later one that does
  /// not is undone); the result is kept if better.  sweeps 0: not tried.
  WorstParams rescue = WorstParams{10, 0.05, 0, 0};
  int rescue_rounds = 3;
  long long rescue_max_inverted = 10;
};

struct OptimizeReport {
  long long inverted_before = 0, inverted_after = 0;  ///< elements with scaled Jacobian <= OptimizeParams::flat
  double min_sj_before = 0, min_sj_after = 0, avg_sj_before = 0, avg_sj_after = 0;
  int slide_rounds = 0;  ///< sliding rounds kept
  int polish_rounds = 0;  ///< polishing rounds kept
  long long inverted_after_first_round = -1;   ///< when give_up_fraction checked it (else -1)
  long long inverted_after_second_round = -1;  ///< the same, after the second round
  int unprojected_rounds = 0;  ///< 1 if a last sliding round without projection was needed
  long long unprojected_inverted = 0;  ///< hexes it left inverted (before the rescue)
  long long fit_samples = 0;  ///< surface samples the boundary missed, in the last round
  long long reverted_vertices = 0;  ///< restored by the polishing's guard, all rounds
  int rescue_rounds = 0;       ///< rounds of the rescue tried
  long long rescue_moves = 0;  ///< vertex moves of the rescue search, when its result was kept
  /// crease vertices made ordinary ones: of three consecutive corners of a boundary quad in a
  /// line on creases, the one farthest from its place on the crease
  long long crease_demoted = 0;
  long long worst_moves = 0;  ///< vertex moves kept by raise_worst_hexes
  double worst_seconds = 0;   ///< its time
  bool kept_input = false;  ///< the optimized positions were worse, the input ones were kept
};

/// Worst-first vertex search, after the energy optimizer, which minimizes a sum and leaves a few
/// hexes far under the rest.  Two phases, each of at most its number of sweeps, and over as soon
/// as a sweep moves nothing:
/// 1. The vertices of every hex under params.below, worst hex first, each moved by a compass
///    search (the best of its free directions at step s, s from size[v] / 4 halved down to
///    size[v] / 100) to where the least scaled Jacobian of its hexes is greatest.  A move is kept
///    only when that least value rises, so the mesh's minimum never falls and no hex inverts.
/// 2. The vertices of the hexes under params.mean_below, moved in the same way to raise the mean
///    scaled Jacobian of their hexes, the least of them kept at or over min(its value,
///    max(params.below, the minimum after phase 1)): phase 1 lowers the average a little
///    (knot: 0.823 -> 0.811) and this wins it back.
/// A surface vertex moves in the directions `slide` leaves free at it (two on a crease, eight
/// in the tangent plane of a surface) and is then put back by `place`, which may update its
/// slide row; an interior one in 18.
/// @param[in]     held  empty, or #V flags of vertices that stay
/// @param[in]     size  #V element sizes
/// @param[in,out] sj    the hexes' scaled Jacobians on return
/// @return the moves kept
long long raise_worst_hexes(HexMesh& mesh, const std::vector<char>& held, const Eigen::VectorXd& size,
                            const std::function<Eigen::Vector3d(Eigen::Index, const Eigen::Vector3d&)>& place,
                            const Slide& slide, const WorstParams& params, Eigen::VectorXd& sj);

/// Optimize the vertex positions of a hex mesh.
/// @param[in]     surface     the surface the on_surface vertices stay on
/// @param[in]     on_surface  #V flags
/// @param[in]     feature     empty, or #V: 1 the vertex stays on a crease of the surface (it
///                            slides along it), 2 on a corner (it is held there)
/// @param[in]     labels      empty, or the patches of the surface and of each boundary vertex:
///                            a vertex then stays on its patches (their crease, their corner)
/// @param[in,out] mesh        #V x 3 positions are changed, #H x 8 kept
/// @return error if an element stays inverted
Status optimize_hex(const TriMesh& surface, const std::vector<char>& on_surface, const std::vector<char>& feature,
                    const SurfaceLabels& labels, const OptimizeParams& params,
                    HexMesh& mesh, OptimizeReport* report = nullptr, StageStats* stats = nullptr);

}  // namespace hexmag
