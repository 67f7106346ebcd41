// The shape geometries a solve shares between its zero pairs and its
// occlusion audit (visibility/shared_shape_geometries.hpp): made once, and
// read they give the answers each reader made alone.

#include <gtest/gtest.h>

#include <stdexcept>

#include "scene_fields.hpp"
#include "visibility/occlusion_audit.hpp"
#include "visibility/shape_facing.hpp"

namespace radfmm {
namespace {

using testing::cachedScene;

TEST(SharedShapeGeometries, MadeOnceAndReadAsEachReaderMadeItsOwn) {
  for (const char* file : {"a.json", "c.json", "d.json"}) {
    SCOPED_TRACE(file);
    const GeneratedScene& scene = cachedScene(file, 3000);
    const SharedShapeGeometries shared(scene.patches);
    ASSERT_TRUE(shared.valid());
    const ShapeFacing own = shapeFacing(scene.patches);
    const ShapeFacing facing = shapeFacing(shared);
    EXPECT_EQ(facing.never, own.never);
    EXPECT_EQ(facing.pairsNever, own.pairsNever);
    const ShapeGeometries* first = &shared.get();
    const double made = shared.seconds();
    const OcclusionAudit alone = auditOcclusion(scene.patches, scene.shapeNames);
    const OcclusionAudit audit = auditOcclusion(shared, scene.shapeNames);
    EXPECT_EQ(&shared.get(), first);  // not made again
    EXPECT_EQ(shared.seconds(), made);
    EXPECT_EQ(audit.needsRays, alone.needsRays);
    EXPECT_EQ(audit.reasons, alone.reasons);
    EXPECT_EQ(audit.cutters, alone.cutters);
    EXPECT_EQ(audit.convexOutward, alone.convexOutward);
  }
  // A patch without a shape: nothing proved, and the audit refuses
  Patches p = cachedScene("a.json", 3000).patches;
  p.shape.pop_back();
  const SharedShapeGeometries none(p);
  EXPECT_FALSE(none.valid());
  EXPECT_EQ(shapeFacing(none).pairsNever, 0);
  EXPECT_THROW(auditOcclusion(none, {"a"}), std::invalid_argument);
}

}  // namespace
}  // namespace radfmm
