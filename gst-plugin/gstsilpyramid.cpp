/* gst-mocap — silpyramid: the silhouette pyramid and its weight maps.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */

/**
 * SECTION:element-silpyramid
 * @title: silpyramid
 *
 * Turns the silhouette that bgsubtract attached to each frame into the pyramid the tree filter
 * matches model silhouettes against, and attaches it as a #GstMocapPyramidMeta. A window around
 * the person (the person's box grown by #GstSilPyramid:margin, at the levels' aspect ratio) is
 * resampled to each level — 80x60, 160x120 and 320x240 by default, as in the paper — and for
 * each level the element computes:
 *
 * * the mask S;
 * * D(S), the distance to the silhouette (0 inside, growing outside);
 * * D(S̄), the distance to the background (0 outside, growing inside);
 * * the shape skeleton S_sk, the ridge of D(S̄), and its distance transform D(S_sk);
 * * the weight map w of the chosen #GstSilPyramid:distance, with α = #GstSilPyramid:core-weight:
 *   `xor` (every pixel 1), `wxor` (w = D(S) + α·D(S̄), Chen et al.) or `nwxor`
 *   (w = D(S) + α·D(S̄)/(D(S̄) + D(S_sk)), the paper's eq. 7: every pixel on the skeleton of a
 *   thin arm weighs as much as one on the skeleton of the torso).
 *
 * Frames pass through unchanged unless #GstSilPyramid:output shows a level's mask, skeleton or
 * weight map (like Figure 3 of the paper), filling the frame: the window as the filter sees it. A frame without a person, or one bgsubtract is still
 * learning on, gets a meta with no levels.
 *
 * silpyramid needs bgsubtract upstream; a frame without a silhouette is an error.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 v4l2src ! videoconvert ! bgsubtract ! silpyramid output=weight ! \
 *     videoconvert ! autovideosink
 * ]| Shows the nwXOR weight map of the finest level: bright near the shape skeleton, blue
 * outside the silhouette.
 * |[
 * gst-launch-1.0 videotestsrc ! bgsubtract ! silpyramid levels=64x48,128x96 distance=wxor ! \
 *     fakesink
 * ]| Two levels and the core-weighted XOR of Chen et al.
 *
 * Since: 0.1
 */

#include "gstsilpyramid.h"

#include <mutex>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "mocapcommon.h"
#include "silhouette/pyramid.h"

GST_DEBUG_CATEGORY_STATIC (gst_sil_pyramid_debug);
#define GST_CAT_DEFAULT gst_sil_pyramid_debug

namespace {

const mocap::PyramidOptions kPyramidDefaults;
constexpr const char *DEFAULT_LEVELS = "80x60,160x120,320x240";
constexpr GstMocapDistance DEFAULT_DISTANCE = GST_MOCAP_DISTANCE_NWXOR;
constexpr GstSilPyramidOutput DEFAULT_OUTPUT = GST_SIL_PYRAMID_OUTPUT_FRAME;
constexpr gint DEFAULT_OUTPUT_LEVEL = -1;

enum {
  PROP_0,
  PROP_LEVELS,
  PROP_DISTANCE,
  PROP_CORE_WEIGHT,
  PROP_MARGIN,
  PROP_OUTPUT,
  PROP_OUTPUT_LEVEL,
};

struct Settings {
  mocap::PyramidOptions pyramid = kPyramidDefaults;
  std::string levels = DEFAULT_LEVELS;
  bool levels_invalid = false;  /* the last levels set did not parse: an error at start */
  std::string bad_levels;
  GstSilPyramidOutput output = DEFAULT_OUTPUT;
  gint output_level = DEFAULT_OUTPUT_LEVEL;
};

struct Inner {
  std::mutex lock;
  Settings settings;
};

/* "80x60,160x120,320x240" -> sizes, coarse to fine. */
bool
parse_levels (const std::string & text, std::vector<cv::Size> &levels)
{
  levels.clear ();
  gchar **parts = g_strsplit (text.c_str (), ",", -1);
  bool ok = parts[0] != NULL;
  for (gchar ** p = parts; ok && *p; p++) {
    guint w = 0, h = 0;
    gchar tail = 0;
    ok = sscanf (g_strstrip (*p), "%ux%u%c", &w, &h, &tail) == 2;
    levels.emplace_back ((int) w, (int) h);
  }
  g_strfreev (parts);
  if (ok) {
    mocap::PyramidOptions check;
    check.levels = levels;
    ok = check.Check ();
    for (size_t i = 1; ok && i < levels.size (); i++)
      ok = levels[i].width > levels[i - 1].width;
  }
  return ok;
}

mocap::SilhouetteDistance
to_core (GstMocapDistance d)
{
  switch (d) {
    case GST_MOCAP_DISTANCE_XOR:
      return mocap::SilhouetteDistance::kXor;
    case GST_MOCAP_DISTANCE_WXOR:
      return mocap::SilhouetteDistance::kWXor;
    case GST_MOCAP_DISTANCE_NWXOR:
    default:
      return mocap::SilhouetteDistance::kNwXor;
  }
}

GstMocapDistance
from_core (mocap::SilhouetteDistance d)
{
  switch (d) {
    case mocap::SilhouetteDistance::kXor:
      return GST_MOCAP_DISTANCE_XOR;
    case mocap::SilhouetteDistance::kWXor:
      return GST_MOCAP_DISTANCE_WXOR;
    case mocap::SilhouetteDistance::kNwXor:
    default:
      return GST_MOCAP_DISTANCE_NWXOR;
  }
}

/* Lays the planes of every level out in one block: floats first, 64-byte aligned. */
struct Layout {
  struct Level {
    gsize dist_outside, dist_inside, dist_skeleton, weight, mask, skeleton;
  };
  std::vector<Level> levels;
  gsize size = 0;

  explicit Layout (const std::vector<cv::Size> &sizes) {
    auto take = [this](gsize bytes) {
      const gsize at = size;
      size = (size + bytes + 63) & ~(gsize) 63;
      return at;
    };
    for (const cv::Size &s : sizes) {
      const gsize px = (gsize) s.area ();
      Level l;
      l.dist_outside = take (px * 4);
      l.dist_inside = take (px * 4);
      l.dist_skeleton = take (px * 4);
      l.weight = take (px * 4);
      l.mask = take (px);
      l.skeleton = take (px);
      levels.push_back (l);
    }
  }
};

/* A level as a picture (BGR, the level's size) for output=mask/skeleton/weight. */
cv::Mat
visualise_level (const GstMocapPyramidLevel & level, GstSilPyramidOutput output)
{
  const cv::Mat mask = mocap::gst::planeMat (level.mask);
  cv::Mat bgr (mask.size (), CV_8UC3, cv::Scalar (0, 0, 0));
  if (output == GST_SIL_PYRAMID_OUTPUT_MASK) {
    bgr.setTo (cv::Scalar (255, 255, 255), mask);
  } else if (output == GST_SIL_PYRAMID_OUTPUT_SKELETON) {
    bgr.setTo (cv::Scalar (110, 110, 110), mask);
    bgr.setTo (cv::Scalar (0, 0, 255), mocap::gst::planeMat (level.skeleton));
  } else if (output == GST_SIL_PYRAMID_OUTPUT_WEIGHT) {
    /* inside: grey by the weight, brightest at the largest inner weight; outside: D(S) in
     * blue, saturating a quarter of the level's height away */
    const cv::Mat weight = mocap::gst::planeMat (level.weight);
    const cv::Mat outside = mocap::gst::planeMat (level.dist_outside);
    double max_inside = 0.0;
    cv::minMaxLoc (weight, NULL, &max_inside, NULL, NULL, mask);
    const float inside_scale = max_inside > 0.0 ? (float) (255.0 / max_inside) : 0.0f;
    const float outside_scale = 180.0f / std::max (1.0f, level.height / 4.0f);
    for (int y = 0; y < bgr.rows; y++) {
      const guint8 *m = mask.ptr<guint8> (y);
      const float *w = weight.ptr<float> (y);
      const float *d = outside.ptr<float> (y);
      cv::Vec3b * out = bgr.ptr<cv::Vec3b> (y);
      for (int x = 0; x < bgr.cols; x++) {
        if (m[x]) {
          const guint8 v = cv::saturate_cast<guint8> (w[x] * inside_scale);
          out[x] = cv::Vec3b (v, v, v);
        } else {
          out[x] = cv::Vec3b (cv::saturate_cast<guint8> (d[x] * outside_scale), 0, 0);
        }
      }
    }
  }
  return bgr;
}

/* Paints a level over the whole frame, as large as the frame's aspect ratio allows: the
 * window as the tree filter sees it. Black when there is no level. */
void
paint_output (GstVideoFrame * frame, const GstMocapPyramidMeta * meta,
    GstSilPyramidOutput output, gint output_level)
{
  const cv::Size working (std::max<int> (1, meta->working_width),
      std::max<int> (1, meta->working_height));
  /* a canvas with the frame's aspect, fine enough for the finest level */
  const int canvas_w = std::max (working.width, 640);
  const cv::Size canvas_size (canvas_w, std::max (1, canvas_w * working.height / working.width));
  cv::Mat canvas (canvas_size, CV_8UC3, cv::Scalar (0, 0, 0));
  if (meta->n_levels > 0) {
    const guint index = output_level < 0 ? meta->n_levels - 1 :
        std::min<guint> ((guint) output_level, meta->n_levels - 1);
    const cv::Mat picture = visualise_level (meta->levels[index], output);
    const double scale = std::min ((double) canvas_size.width / picture.cols,
        (double) canvas_size.height / picture.rows);
    const cv::Size fitted (std::max (1, (int) (picture.cols * scale)),
        std::max (1, (int) (picture.rows * scale)));
    const cv::Rect place ((canvas_size.width - fitted.width) / 2,
        (canvas_size.height - fitted.height) / 2, fitted.width, fitted.height);
    cv::resize (picture, canvas (place), fitted, 0, 0, cv::INTER_NEAREST);
  }
  mocap::gst::paintFrame (frame, canvas);
}

}  // namespace

struct _GstSilPyramid {
  GstVideoFilter parent;
  Inner *inner;
};

#define gst_sil_pyramid_parent_class parent_class
G_DEFINE_TYPE (GstSilPyramid, gst_sil_pyramid, GST_TYPE_VIDEO_FILTER);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (silpyramid, "silpyramid", GST_RANK_NONE,
    GST_TYPE_SIL_PYRAMID, GST_DEBUG_CATEGORY_INIT (gst_sil_pyramid_debug, "silpyramid", 0,
        "mocap silhouette pyramid"));

#define GST_TYPE_SIL_PYRAMID_OUTPUT (gst_sil_pyramid_output_get_type ())
static GType
gst_sil_pyramid_output_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {GST_SIL_PYRAMID_OUTPUT_FRAME, "The frame unchanged (the pyramid is in the meta)", "frame"},
    {GST_SIL_PYRAMID_OUTPUT_MASK, "A level's mask", "mask"},
    {GST_SIL_PYRAMID_OUTPUT_SKELETON, "A level's mask (grey) and shape skeleton (red)",
        "skeleton"},
    {GST_SIL_PYRAMID_OUTPUT_WEIGHT,
          "A level's weight map: grey inside by weight, blue outside by distance", "weight"},
    {0, NULL, NULL},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstSilPyramidOutput", values));
  return (GType) type;
}

static void
gst_sil_pyramid_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  GstSilPyramid *self = GST_SIL_PYRAMID (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_LEVELS:{
      const gchar *text = g_value_get_string (value);
      std::vector<cv::Size> levels;
      if (text && parse_levels (text, levels)) {
        s.pyramid.levels = levels;
        s.levels = text;
        s.levels_invalid = false;
      } else {
        GST_WARNING_OBJECT (self, "invalid levels \"%s\"", text ? text : "(null)");
        s.bad_levels = text ? text : "(null)";
        s.levels_invalid = true;
      }
      break;
    }
    case PROP_DISTANCE:
      s.pyramid.distance = to_core ((GstMocapDistance) g_value_get_enum (value));
      break;
    case PROP_CORE_WEIGHT:
      s.pyramid.core_weight = (float) g_value_get_double (value);
      break;
    case PROP_MARGIN:
      s.pyramid.margin = (float) g_value_get_double (value);
      break;
    case PROP_OUTPUT:
      s.output = (GstSilPyramidOutput) g_value_get_enum (value);
      break;
    case PROP_OUTPUT_LEVEL:
      s.output_level = g_value_get_int (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static void
gst_sil_pyramid_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  GstSilPyramid *self = GST_SIL_PYRAMID (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  const Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_LEVELS:
      g_value_set_string (value, s.levels.c_str ());
      break;
    case PROP_DISTANCE:
      g_value_set_enum (value, from_core (s.pyramid.distance));
      break;
    case PROP_CORE_WEIGHT:
      g_value_set_double (value, s.pyramid.core_weight);
      break;
    case PROP_MARGIN:
      g_value_set_double (value, s.pyramid.margin);
      break;
    case PROP_OUTPUT:
      g_value_set_enum (value, s.output);
      break;
    case PROP_OUTPUT_LEVEL:
      g_value_set_int (value, s.output_level);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static gboolean
gst_sil_pyramid_start (GstBaseTransform * trans)
{
  GstSilPyramid *self = GST_SIL_PYRAMID (trans);
  std::string bad;
  bool invalid;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    bad = self->inner->settings.bad_levels;
    invalid = self->inner->settings.levels_invalid;
  }
  if (invalid) {
    GST_ELEMENT_ERROR (self, LIBRARY, SETTINGS,
        ("Invalid levels \"%s\".", bad.c_str ()),
        ("levels is a comma-separated list of 1 to 4 sizes WIDTHxHEIGHT, coarse to fine, of "
            "one aspect ratio and at least 4x4, e.g. %s.", DEFAULT_LEVELS));
    return FALSE;
  }
  return TRUE;
}

static GstFlowReturn
gst_sil_pyramid_transform_frame_ip (GstVideoFilter * filter, GstVideoFrame * frame)
{
  GstSilPyramid *self = GST_SIL_PYRAMID (filter);
  Settings settings;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    settings = self->inner->settings;
  }

  const GstMocapSilhouetteMeta *silhouette =
      gst_buffer_get_mocap_silhouette_meta (frame->buffer);
  if (!silhouette) {
    GST_ELEMENT_ERROR (self, STREAM, FAILED,
        ("silpyramid received a frame without a silhouette: put bgsubtract before it."),
        ("The frame carries no GstMocapSilhouetteMeta. A working chain is "
            "'... ! videoconvert ! bgsubtract ! silpyramid ! ...'."));
    return GST_FLOW_ERROR;
  }

  const mocap::PyramidOptions & options = settings.pyramid;
  const bool has_person = silhouette->state == GST_MOCAP_SILHOUETTE_READY &&
      silhouette->person.width > 0 && silhouette->person.height > 0 &&
      silhouette->mask.data != NULL;
  const cv::Rect window = has_person ?
      mocap::pyramidWindow (cv::Rect (silhouette->person.x, silhouette->person.y,
          silhouette->person.width, silhouette->person.height), options.levels[0],
      options.margin) : cv::Rect ();

  GBytes *storage = NULL;
  guint8 *block = NULL;
  const Layout layout (has_person ? options.levels : std::vector<cv::Size> ());
  if (has_person) {
    storage = mocap::gst::allocBytes (layout.size);
    block = (guint8 *) const_cast<gpointer> (g_bytes_get_data (storage, NULL));
  }

  GstMocapPyramidMeta *meta = gst_buffer_add_mocap_pyramid_meta (frame->buffer, storage);
  meta->state = silhouette->state;
  meta->distance = from_core (options.distance);
  meta->core_weight = options.core_weight;
  meta->working_width = silhouette->mask.width;
  meta->working_height = silhouette->mask.height;
  meta->window = GstMocapRect { window.x, window.y, window.width, window.height };
  meta->n_levels = has_person ? (guint) options.levels.size () : 0;

  const cv::Mat mask = mocap::gst::planeMat (silhouette->mask);
  for (guint i = 0; i < meta->n_levels; i++) {
    const cv::Size size = options.levels[i];
    const Layout::Level & at = layout.levels[i];
    mocap::PyramidLevel level;
    level.mask = cv::Mat (size, CV_8U, block + at.mask);
    level.skeleton = cv::Mat (size, CV_8U, block + at.skeleton);
    level.dist_outside = cv::Mat (size, CV_32F, block + at.dist_outside);
    level.dist_inside = cv::Mat (size, CV_32F, block + at.dist_inside);
    level.dist_skeleton = cv::Mat (size, CV_32F, block + at.dist_skeleton);
    level.weight = cv::Mat (size, CV_32F, block + at.weight);
    mocap::resampleWindow (mask, window, level.mask);
    mocap::computeLevel (level, options);
    g_assert (level.weight.data == block + at.weight);

    GstMocapPyramidLevel & out = meta->levels[i];
    out.width = (guint) size.width;
    out.height = (guint) size.height;
    mocap::gst::setPlane (out.mask, level.mask);
    mocap::gst::setPlane (out.dist_outside, level.dist_outside);
    mocap::gst::setPlane (out.dist_inside, level.dist_inside);
    mocap::gst::setPlane (out.skeleton, level.skeleton);
    mocap::gst::setPlane (out.dist_skeleton, level.dist_skeleton);
    mocap::gst::setPlane (out.weight, level.weight);
    out.inside_weight_sum = level.inside_weight_sum;
  }
  if (storage)
    g_bytes_unref (storage);

  if (settings.output != GST_SIL_PYRAMID_OUTPUT_FRAME)
    paint_output (frame, meta, settings.output, settings.output_level);
  return GST_FLOW_OK;
}

static GstFlowReturn
gst_sil_pyramid_transform_ip (GstBaseTransform * trans, GstBuffer * buffer)
{
  if (!mocap::gst::checkFrame (GST_ELEMENT (trans), buffer, &GST_VIDEO_FILTER (trans)->in_info))
    return GST_FLOW_ERROR;
  return GST_BASE_TRANSFORM_CLASS (parent_class)->transform_ip (trans, buffer);
}

static void
gst_sil_pyramid_finalize (GObject * object)
{
  GstSilPyramid *self = GST_SIL_PYRAMID (object);
  delete self->inner;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_sil_pyramid_init (GstSilPyramid * self)
{
  self->inner = new Inner ();
}

static void
gst_sil_pyramid_class_init (GstSilPyramidClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  GstVideoFilterClass *filter_class = GST_VIDEO_FILTER_CLASS (klass);
  const GParamFlags flags = (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS);
  const GParamFlags playing = (GParamFlags) (flags | GST_PARAM_MUTABLE_PLAYING);
  const GParamFlags ready = (GParamFlags) (flags | GST_PARAM_MUTABLE_READY);

  gobject_class->set_property = gst_sil_pyramid_set_property;
  gobject_class->get_property = gst_sil_pyramid_get_property;
  gobject_class->finalize = gst_sil_pyramid_finalize;

  g_object_class_install_property (gobject_class, PROP_LEVELS,
      g_param_spec_string ("levels", "Levels",
          "Sizes of the pyramid levels, coarse to fine, as WIDTHxHEIGHT separated by commas "
          "(1 to 4 levels of one aspect ratio)", DEFAULT_LEVELS, ready));
  g_object_class_install_property (gobject_class, PROP_DISTANCE,
      g_param_spec_enum ("distance", "Distance",
          "Silhouette distance whose weight map is computed", GST_TYPE_MOCAP_DISTANCE,
          DEFAULT_DISTANCE, playing));
  g_object_class_install_property (gobject_class, PROP_CORE_WEIGHT,
      g_param_spec_double ("core-weight", "Core weight",
          "alpha of eq. 6 and 7: how much more a missed pixel inside the silhouette costs than "
          "one outside", 0.0, 100.0, kPyramidDefaults.core_weight, playing));
  g_object_class_install_property (gobject_class, PROP_MARGIN,
      g_param_spec_double ("margin", "Margin",
          "Room around the person's box in the window, as a fraction of the box's larger side",
          0.0, 2.0, kPyramidDefaults.margin, playing));
  g_object_class_install_property (gobject_class, PROP_OUTPUT,
      g_param_spec_enum ("output", "Output",
          "What the element outputs: the frame unchanged, or a level's mask, skeleton or "
          "weight map filling the frame (the window around the person, as the filter sees it)", GST_TYPE_SIL_PYRAMID_OUTPUT,
          DEFAULT_OUTPUT, playing));
  g_object_class_install_property (gobject_class, PROP_OUTPUT_LEVEL,
      g_param_spec_int ("output-level", "Output level",
          "Which level output shows, 0 the coarsest; -1 the finest", -1,
          GST_MOCAP_PYRAMID_MAX_LEVELS - 1, DEFAULT_OUTPUT_LEVEL, playing));

  gst_element_class_set_static_metadata (element_class,
      "Silhouette pyramid", "Filter/Analyzer/Video",
      "Computes per pyramid level the silhouette's distance transforms, shape skeleton and "
      "the weight map of the XOR, wXOR or nwXOR silhouette distance, as metadata",
      "gst-mocap developers");
  gst_element_class_add_static_metadata (element_class, "example",
      "gst-launch-1.0 mocapsrc ! bgsubtract ! silpyramid output=weight ! videoconvert ! autovideosink");

  GstCaps *caps = gst_caps_from_string (MOCAP_VIDEO_CAPS);
  gst_element_class_add_pad_template (element_class,
      gst_pad_template_new ("sink", GST_PAD_SINK, GST_PAD_ALWAYS, caps));
  gst_element_class_add_pad_template (element_class,
      gst_pad_template_new ("src", GST_PAD_SRC, GST_PAD_ALWAYS, caps));
  gst_caps_unref (caps);

  trans_class->start = GST_DEBUG_FUNCPTR (gst_sil_pyramid_start);
  trans_class->transform_ip = GST_DEBUG_FUNCPTR (gst_sil_pyramid_transform_ip);
  filter_class->transform_frame_ip = GST_DEBUG_FUNCPTR (gst_sil_pyramid_transform_frame_ip);

  gst_type_mark_as_plugin_api (GST_TYPE_SIL_PYRAMID_OUTPUT, (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_MOCAP_DISTANCE, (GstPluginAPIFlags) 0);
}
