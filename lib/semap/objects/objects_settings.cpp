#include "semap/objects/objects_settings.hpp"

namespace semap {

SettingTable Settings(ObjectsStepConfig& c) {
  return {
      Switch("no-objects", &c.skip, "no objects step: no planes, no label refinement, no objects.json"),
      Choice("refine", &c.refine.mode, ParseRefineMode, ToString,
             "segments (default): label whole geometric segments by the posts' votes; none: point by point"),
      Real("segment-share", &c.refine.min_share, "", "a label with this share of a segment is present in it",
           "(0, 1]"),
      Real("segment-post-share", &c.refine.post_share, "",
           "a segment is not labeled whole when a second label has 3 posts and this share of the best "
           "label's posts in it (an object on another); 0 = off",
           "[0, 1]"),
      Integer("segment-keep-posts", &c.refine.keep_posts, "",
              "in a segment labeled whole, a second label with this many posts in it keeps its voxels (a "
              "monitor on a desk); 0 = off",
              ">= 0"),
      Real("plane-support", &c.refine.plane_support_m, "m",
           "a voxel on a floor or wall keeps its label within this of a same-label post", "> 0"),
      Switch("labels-on-floor", &c.refine.labels_on_floor,
             "floor and ceiling voxels keep labels near same-label posts, like a wall's (a rug); default: none"),
      Real("plane-distance", &c.planes.distance_m, "m", "a voxel this close to a dominant plane lies on it", "> 0"),
      Real("plane-extent", &c.planes.min_extent_m, "m",
           "a dominant plane (floor, wall, ceiling) spans this along both axes", "> 0"),
      Integer("max-planes", &c.planes.max_planes, "", "dominant planes looked for", "[0, 1000]"),
      Integer("min-object-points", &c.objects.min_points, "", "smaller instances are dropped [voxels]", ">= 1"),
      Real("min-object-score", &c.objects.min_score, "",
           "an instance whose posts' mean detector score is below this is dropped; 0 = keep all", "[0, 1]"),
      Real("object-merge", &c.objects.post_merge_m, "m",
           "posts closer than this are one object (and so are the pieces that hold them)", "> 0"),
      Real("stack-gap", &c.objects.stack_gap_m, "m",
           "same-label pieces over one another (footprints shared) at most this far apart in height are one object",
           ">= 0"),
      Real("object-box-share", &c.objects.box_share, "",
           "two pieces of a label are one object when this share of the boxes that reached one reached the "
           "other too (a desk behind a chair); 0 = off",
           "[0, 1]"),
      Real("object-split", &c.objects.split_m, "m",
           "a piece that two boxes of one frame reached mostly, their beam ends this far apart, in two frames, "
           "holds two objects (and so on): split by k-means; 0 = off",
           ">= 0"),
      Real("object-look-alike", &c.objects.look_alike_share, "",
           "an object this share inside the box of another label's object, never detected in the same frame, "
           "is that object under a look-alike label (a door for a file cabinet): merged; 0 = off",
           "[0, 1]"),
      Text("expect", &c.expect, "LABEL=N,...", "expected instances per label: split by k-means (chair=4,desk=3)"),
  };
}

}  // namespace semap
