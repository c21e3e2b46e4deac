#include <gtest/gtest.h>

#include <algorithm>

#include "hexmag/aabb.h"
#include "hexmag/pipeline.h"
#include "hexmag/quality.h"
#include "hexmag/segment.h"
#include "test_util.h"

using namespace hexmag;

TEST(PipelineGrid, AMeshUnderTheAverageBoundIsMadeAgainWithTheCoreClosedAndTheBetterKept) {
  // The torus at 1,500 hexes, unmagnified, averages under 0.85: the pipeline makes it again with
  // the core's concave steps closed and keeps that mesh only if it is better (valid, a greater
  // mean, a least no lower, the same genus).  With the bound off or under the first mesh's mean,
  // no second mesh is made and the result is the first one, vertex for vertex.
  Segmentation seg;
  SegmentParams sp;
  sp.target_faces = 3000;
  ASSERT_TRUE(segment_surface(test::torus(1.0, 0.3, 96, 32), sp, seg).ok());
  ASSERT_TRUE(select_rois("none", {}, sp, seg).ok());
  auto run = [&](double below, PipelineResult& out, std::vector<StageStats>& st) {
    PipelineParams p;
    p.grid.target_hexes = 1500;
    p.grid_fill_below = below;
    const Status s = run_pipeline(seg, p, out, &st);
    ASSERT_TRUE(s.ok()) << s.message();
    ASSERT_TRUE(out.optimized.ok()) << out.optimized.message();
  };
  auto closed_stage = [](const std::vector<StageStats>& st) {
    return std::any_of(st.begin(), st.end(), [](const StageStats& x) { return x.name == "extract grid (closed core)"; });
  };
  PipelineResult off, on, low;
  std::vector<StageStats> st_off, st_on, st_low;
  run(0, off, st_off);
  const Eigen::VectorXd sj0 = scaled_jacobian(off.mesh);
  ASSERT_LT(sj0.mean(), 0.85) << "the torus no longer tests the second mesh";
  EXPECT_FALSE(closed_stage(st_off));
  EXPECT_EQ(off.core_fill, -1);
  run(0.85, on, st_on);
  EXPECT_TRUE(closed_stage(st_on));
  const Eigen::VectorXd sj1 = scaled_jacobian(on.mesh);
  EXPECT_EQ(surface_genus(hex_boundary_surface(on.mesh).F), 1);
  EXPECT_GT(sj1.minCoeff(), 0);
  EXPECT_GE(sj1.minCoeff(), std::min(sj0.minCoeff(), 0.3));
  EXPECT_GE(sj1.mean(), sj0.mean());
  // on this torus the closing is the better mesh (ExtractGrid.ClosingTheCoresConcaveSteps...)
  EXPECT_EQ(on.core_fill, 0.2);
  EXPECT_GT(sj1.mean(), sj0.mean() + 0.005);
  RecordProperty("first_avg_sj", std::to_string(sj0.mean()));
  RecordProperty("kept_avg_sj", std::to_string(sj1.mean()));
  run(sj0.mean() - 0.01, low, st_low);
  EXPECT_FALSE(closed_stage(st_low));
  ASSERT_EQ(low.mesh.V.rows(), off.mesh.V.rows());
  EXPECT_EQ((low.mesh.V - off.mesh.V).cwiseAbs().maxCoeff(), 0.0);
}
