// From per-pixel classes to a clean silhouette mask and the person's bounding box.
#pragma once

#include <opencv2/core.hpp>

namespace mocap {

/// Options of extractSilhouette. Areas are in pixels of the working resolution.
struct MaskCleanupOptions {
  int open_radius = 1;     ///< opening removes specks up to about this radius
  int close_radius = 2;    ///< closing bridges gaps up to about twice this
  int min_area = 80;       ///< blobs smaller than this are dropped
  int max_hole_area = 60;  ///< holes up to this size inside a blob are filled; larger ones (the
                           ///< background seen between an arm and the body) are kept
  int texture_reach = 10;  ///< kTexture pixels join the silhouette up to this far (in steps of
                           ///< a pixel, 8-connected) from colour foreground: a camouflaged head
                           ///< is ~10 px tall at 320×240; a moving flag in the background that
                           ///< touches a person does not take over the silhouette
  bool Check() const;
};

struct SilhouetteSummary {
  cv::Rect person;       ///< the person: the largest blob and the blobs that touch its box
  int person_area = 0;   ///< foreground pixels of the person
  int n_blobs = 0;       ///< separate blobs kept, the person's pieces counted as one
  int foreground = 0;    ///< foreground pixels in the whole mask
};

/// Turns `classes` (CV_8U PixelClass values) into `mask` (CV_8U, 255 = foreground): keeps the
/// foreground class and the texture pixels within texture_reach of it, opens and closes them,
/// drops blobs smaller than min_area or with too little colour foreground (under half of
/// min_area, or under a quarter of the blob: texture only extends a silhouette) and fills small
/// holes. `mask` may be a header over memory the caller owns (it must then be `classes.size()`
/// and CV_8U).
SilhouetteSummary extractSilhouette(const cv::Mat& classes, const MaskCleanupOptions& options,
                                    cv::Mat& mask);

}  // namespace mocap
