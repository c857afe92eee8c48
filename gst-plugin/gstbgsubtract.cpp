/* gst-mocap — bgsubtract: colour background subtraction.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */

/**
 * SECTION:element-bgsubtract
 * @title: bgsubtract
 *
 * Finds the person in front of a static background and attaches the silhouette to every frame
 * as a #GstMocapSilhouetteMeta: a binary mask at the working resolution (320 pixels wide by
 * default, whatever the input size), the person's bounding box, and whether the background is
 * still being learnt. The frames themselves pass through unchanged unless #GstBgSubtract:output
 * asks to see the mask.
 *
 * Each pixel of the background is a Gaussian over its chromaticity (colour divided by
 * intensity, as in Okada & Stenger §2.2) and its brightness. A pixel is foreground when its
 * chromaticity is further than #GstBgSubtract:threshold (a Mahalanobis distance) from the
 * background's, when it is brighter than the background by as much, or when it has the
 * background's hue but is darker than #GstBgSubtract:shadow-min times its brightness. Darker
 * pixels of the background's hue above that ratio are shadows and stay background. A change of
 * brightness of the whole image (a cloud, auto exposure) is divided out first.
 *
 * Colour cannot find a person where they have the background's colour: a bald head over a beige
 * path. There the texture test looks at the brightness gradients instead: a shadow or a change
 * of light scales the background's gradients, a person hides them and brings edges of their own.
 * A pixel whose gradients differ from the background's (scaled by its brightness ratio) by more
 * than #GstBgSubtract:texture-threshold times the noise joins the silhouette when it is part of
 * a blob of colour foreground; on its own it never makes one.
 *
 * The background is learnt from the first #GstBgSubtract:learn-frames frames with a per-pixel
 * median, so people who walk through them are not learnt; or it is taken from an image of the
 * empty scene (#GstBgSubtract:background-location). Afterwards background pixels are blended
 * into the model at #GstBgSubtract:adapt-rate. The `relearn` action signal starts learning
 * again. Until the model is learnt, the silhouette is empty and marked as learning.
 *
 * The mask is cleaned: an opening removes specks, a closing bridges small gaps, blobs smaller
 * than #GstBgSubtract:min-area are dropped and small holes filled. The person is the largest blob
 * with the pieces that touch it.
 *
 * When the model is learnt the element posts an element message named `bgsubtract`:
 *
 * * `learned` (boolean): %TRUE
 * * `frames` (uint): frames the model was learnt from (0 for a background image)
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 v4l2src ! videoconvert ! bgsubtract output=tint ! videoconvert ! autovideosink
 * ]| Shows the person tinted magenta and cast shadows tinted blue.
 * |[
 * gst-launch-1.0 filesrc location=scene.avi ! decodebin ! videoconvert ! \
 *     bgsubtract learn-frames=50 ! silpyramid ! fakesink
 * ]| Feeds the silhouettes to silpyramid.
 *
 * Since: 0.1
 */

#include "gstbgsubtract.h"

#include <cmath>
#include <memory>
#include <mutex>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "background/background_model.h"
#include "background/silhouette_mask.h"
#include "mocapcommon.h"

GST_DEBUG_CATEGORY_STATIC (gst_bg_subtract_debug);
#define GST_CAT_DEFAULT gst_bg_subtract_debug

namespace {

const mocap::BackgroundOptions kBackgroundDefaults;
const mocap::MaskCleanupOptions kCleanupDefaults;
constexpr guint DEFAULT_WORKING_WIDTH = 320;
constexpr GstBgSubtractOutput DEFAULT_OUTPUT = GST_BG_SUBTRACT_OUTPUT_FRAME;
constexpr guint MAX_LEARN_FRAMES = 300;

/* Colours of output=tint (BGR) and their opacity. */
const cv::Vec3b kTintForeground (255, 0, 255);
const cv::Vec3b kTintShadow (255, 96, 0);
constexpr guint8 kTintForegroundAlpha = 140;
constexpr guint8 kTintShadowAlpha = 90;

enum {
  PROP_0,
  PROP_THRESHOLD,
  PROP_SHADOW_MIN,
  PROP_TEXTURE_THRESHOLD,
  PROP_LEARN_FRAMES,
  PROP_ADAPT_RATE,
  PROP_COMPENSATE_GAIN,
  PROP_MIN_AREA,
  PROP_WORKING_WIDTH,
  PROP_BACKGROUND_LOCATION,
  PROP_OUTPUT,
};

enum {
  SIGNAL_RELEARN,
  LAST_SIGNAL,
};

guint signals[LAST_SIGNAL];

struct Settings {
  mocap::BackgroundOptions background = kBackgroundDefaults;
  mocap::MaskCleanupOptions cleanup = kCleanupDefaults;
  guint working_width = DEFAULT_WORKING_WIDTH;
  std::string background_location;
  GstBgSubtractOutput output = DEFAULT_OUTPUT;
};

/* Per-caps state, built in set_info. */
struct State {
  GstVideoInfo in_info;
  cv::Mat bgr;          /* the frame at the working resolution */
  cv::Mat classes;      /* mocap::PixelClass per pixel */
  std::unique_ptr<mocap::BackgroundModel> model;

};

struct Inner {
  std::mutex lock;              /* guards settings and relearn */
  Settings settings;
  bool relearn = false;

  /* streaming thread only (and start/stop/set_info, which it does not overlap) */
  std::unique_ptr<State> state;
  cv::Mat background_image;     /* BGR, as read from background-location */
};

}  // namespace

struct _GstBgSubtract {
  GstVideoFilter parent;
  Inner *inner;
};

#define gst_bg_subtract_parent_class parent_class
G_DEFINE_TYPE (GstBgSubtract, gst_bg_subtract, GST_TYPE_VIDEO_FILTER);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (bgsubtract, "bgsubtract", GST_RANK_NONE,
    GST_TYPE_BG_SUBTRACT, GST_DEBUG_CATEGORY_INIT (gst_bg_subtract_debug, "bgsubtract", 0,
        "mocap colour background subtraction"));

#define GST_TYPE_BG_SUBTRACT_OUTPUT (gst_bg_subtract_output_get_type ())
static GType
gst_bg_subtract_output_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {GST_BG_SUBTRACT_OUTPUT_FRAME, "The frame unchanged (the silhouette is in the meta)",
        "frame"},
    {GST_BG_SUBTRACT_OUTPUT_MASK, "The mask, white on black", "mask"},
    {GST_BG_SUBTRACT_OUTPUT_TINT, "The frame, foreground tinted magenta and shadows blue",
        "tint"},
    {0, NULL, NULL},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstBgSubtractOutput", values));
  return (GType) type;
}

static void
gst_bg_subtract_relearn (GstBgSubtract * self)
{
  GST_INFO_OBJECT (self, "relearning the background");
  std::lock_guard<std::mutex> guard (self->inner->lock);
  self->inner->relearn = true;
}

static void
gst_bg_subtract_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  GstBgSubtract *self = GST_BG_SUBTRACT (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_THRESHOLD:
      s.background.threshold = g_value_get_double (value);
      break;
    case PROP_SHADOW_MIN:
      s.background.shadow_min = g_value_get_double (value);
      break;
    case PROP_TEXTURE_THRESHOLD:
      s.background.texture_threshold = g_value_get_double (value);
      break;
    case PROP_LEARN_FRAMES:
      s.background.learn_frames = (int) g_value_get_uint (value);
      break;
    case PROP_ADAPT_RATE:
      s.background.adapt_rate = g_value_get_double (value);
      break;
    case PROP_COMPENSATE_GAIN:
      s.background.compensate_gain = g_value_get_boolean (value);
      break;
    case PROP_MIN_AREA:
      s.cleanup.min_area = (int) g_value_get_uint (value);
      break;
    case PROP_WORKING_WIDTH:
      s.working_width = g_value_get_uint (value);
      break;
    case PROP_BACKGROUND_LOCATION:{
      const gchar *location = g_value_get_string (value);
      s.background_location = location ? location : "";
      break;
    }
    case PROP_OUTPUT:
      s.output = (GstBgSubtractOutput) g_value_get_enum (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static void
gst_bg_subtract_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  GstBgSubtract *self = GST_BG_SUBTRACT (object);
  std::lock_guard<std::mutex> guard (self->inner->lock);
  const Settings & s = self->inner->settings;
  switch (prop_id) {
    case PROP_THRESHOLD:
      g_value_set_double (value, s.background.threshold);
      break;
    case PROP_SHADOW_MIN:
      g_value_set_double (value, s.background.shadow_min);
      break;
    case PROP_TEXTURE_THRESHOLD:
      g_value_set_double (value, s.background.texture_threshold);
      break;
    case PROP_LEARN_FRAMES:
      g_value_set_uint (value, (guint) s.background.learn_frames);
      break;
    case PROP_ADAPT_RATE:
      g_value_set_double (value, s.background.adapt_rate);
      break;
    case PROP_COMPENSATE_GAIN:
      g_value_set_boolean (value, s.background.compensate_gain);
      break;
    case PROP_MIN_AREA:
      g_value_set_uint (value, (guint) s.cleanup.min_area);
      break;
    case PROP_WORKING_WIDTH:
      g_value_set_uint (value, s.working_width);
      break;
    case PROP_BACKGROUND_LOCATION:
      g_value_set_string (value,
          s.background_location.empty () ? NULL : s.background_location.c_str ());
      break;
    case PROP_OUTPUT:
      g_value_set_enum (value, s.output);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
}

static gboolean
gst_bg_subtract_start (GstBaseTransform * trans)
{
  GstBgSubtract *self = GST_BG_SUBTRACT (trans);
  std::string location;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    location = self->inner->settings.background_location;
    self->inner->relearn = false;
  }
  self->inner->background_image.release ();
  if (location.empty ())
    return TRUE;

  const gboolean exists = g_file_test (location.c_str (), G_FILE_TEST_IS_REGULAR);
  cv::Mat image;
  if (exists) {
    try {
      image = cv::imread (location, cv::IMREAD_COLOR);
    }
    catch (const cv::Exception & e) {
      GST_WARNING_OBJECT (self, "OpenCV: %s", e.what ());
    }
  }
  if (image.empty ()) {
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ,
        ("Could not read the background image \"%s\".", location.c_str ()),
        ("%s. background-location must name a PNG or JPEG picture of the empty scene, "
            "or be unset to learn the background from the first frames.",
            exists ? "The file is not an image OpenCV can decode" : "There is no such file"));
    return FALSE;
  }
  GST_INFO_OBJECT (self, "background image %s: %dx%d", location.c_str (), image.cols,
      image.rows);
  self->inner->background_image = image;
  return TRUE;
}

static gboolean
gst_bg_subtract_stop (GstBaseTransform * trans)
{
  GstBgSubtract *self = GST_BG_SUBTRACT (trans);
  self->inner->state.reset ();
  self->inner->background_image.release ();
  return TRUE;
}

/* The working size: at most working-width wide, never larger than the input, with the input's
 * display aspect ratio so that silhouettes keep their shape; even, as 4:2:0 chroma needs. */
static cv::Size
working_size (const GstVideoInfo * info, guint working_width)
{
  const gint w = std::max (2, std::min ((gint) working_width, GST_VIDEO_INFO_WIDTH (info)) & ~1);
  const gdouble par = (gdouble) GST_VIDEO_INFO_PAR_N (info) / MAX (GST_VIDEO_INFO_PAR_D (info), 1);
  const gdouble dar = GST_VIDEO_INFO_WIDTH (info) * par / GST_VIDEO_INFO_HEIGHT (info);
  return cv::Size (w, std::max (2, 2 * (gint) std::lround (w / dar / 2)));
}

static void
learn_from_background_image (GstBgSubtract * self, State & state)
{
  const cv::Mat & image = self->inner->background_image;
  const cv::Size size = state.model->size ();
  const double image_aspect = (double) image.cols / image.rows;
  const double aspect = (double) size.width / size.height;
  if (std::fabs (image_aspect / aspect - 1.0) > 0.02)
    GST_ELEMENT_WARNING (self, STREAM, FORMAT,
        ("The background image (%dx%d) does not have the video's aspect ratio; it is stretched.",
            image.cols, image.rows), (NULL));
  cv::Mat resized;
  cv::resize (image, resized, size, 0, 0, cv::INTER_AREA);
  state.model->learnFromImage (resized);
}

static gboolean
gst_bg_subtract_set_info (GstVideoFilter * filter, GstCaps * incaps, GstVideoInfo * in_info,
    GstCaps * outcaps, GstVideoInfo * out_info)
{
  GstBgSubtract *self = GST_BG_SUBTRACT (filter);
  Settings settings;
  {
    std::lock_guard<std::mutex> guard (self->inner->lock);
    settings = self->inner->settings;
  }

  auto state = std::make_unique<State> ();
  state->in_info = *in_info;
  const cv::Size size = working_size (in_info, settings.working_width);
  state->bgr.create (size, CV_8UC3);

  /* A new input size means a new model (the camera may have changed its field of view); a new
   * format at the same size keeps what was learnt. */
  State *old = self->inner->state.get ();
  if (old && old->model && old->model->size () == size &&
      GST_VIDEO_INFO_WIDTH (&old->in_info) == GST_VIDEO_INFO_WIDTH (in_info) &&
      GST_VIDEO_INFO_HEIGHT (&old->in_info) == GST_VIDEO_INFO_HEIGHT (in_info)) {
    state->model = std::move (old->model);
  } else {
    if (old && old->model)
      GST_ELEMENT_WARNING (self, STREAM, FORMAT,
          ("The input resolution changed from %dx%d to %dx%d: relearning the background.",
              GST_VIDEO_INFO_WIDTH (&old->in_info), GST_VIDEO_INFO_HEIGHT (&old->in_info),
              GST_VIDEO_INFO_WIDTH (in_info), GST_VIDEO_INFO_HEIGHT (in_info)), (NULL));
    state->model = std::make_unique<mocap::BackgroundModel> (size, settings.background);
    if (!self->inner->background_image.empty ())
      learn_from_background_image (self, *state);
  }
  GST_INFO_OBJECT (self, "%dx%d %s -> working resolution %dx%d",
      GST_VIDEO_INFO_WIDTH (in_info), GST_VIDEO_INFO_HEIGHT (in_info),
      gst_video_format_to_string (GST_VIDEO_INFO_FORMAT (in_info)), size.width, size.height);
  self->inner->state = std::move (state);
  return TRUE;
}

static void
paint_output (GstVideoFrame * frame, GstBgSubtractOutput output, const cv::Mat & mask,
    const cv::Mat & classes)
{
  if (output == GST_BG_SUBTRACT_OUTPUT_MASK) {
    cv::Mat bgr;
    cv::cvtColor (mask, bgr, cv::COLOR_GRAY2BGR);
    mocap::gst::paintFrame (frame, bgr);
  } else if (output == GST_BG_SUBTRACT_OUTPUT_TINT && !classes.empty ()) {
    cv::Mat colour (mask.size (), CV_8UC3, cv::Scalar (0, 0, 0));
    cv::Mat alpha (mask.size (), CV_8U, cv::Scalar (0));
    colour.setTo (kTintShadow, classes == (int) mocap::PixelClass::kShadow);
    alpha.setTo (kTintShadowAlpha, classes == (int) mocap::PixelClass::kShadow);
    colour.setTo (kTintForeground, mask);
    alpha.setTo (kTintForegroundAlpha, mask);
    mocap::gst::paintFrame (frame, colour, alpha);
  }
}

static GstFlowReturn
gst_bg_subtract_transform_frame_ip (GstVideoFilter * filter, GstVideoFrame * frame)
{
  GstBgSubtract *self = GST_BG_SUBTRACT (filter);
  Inner *inner = self->inner;
  Settings settings;
  bool relearn;
  {
    std::lock_guard<std::mutex> guard (inner->lock);
    settings = inner->settings;
    relearn = inner->relearn;
    inner->relearn = false;
  }
  State *state = inner->state.get ();
  if (!state) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, (NULL), ("a frame before caps"));
    return GST_FLOW_NOT_NEGOTIATED;
  }
  mocap::BackgroundModel & model = *state->model;

  settings.background.learn_frames =
      std::min<int> (settings.background.learn_frames, MAX_LEARN_FRAMES);
  model.setOptions (settings.background);
  if (relearn) {
    model.reset ();
    if (!inner->background_image.empty ())
      learn_from_background_image (self, *state);
  }

  mocap::gst::frameToBgr (frame, state->bgr);

  const cv::Size size = model.size ();
  const gsize mask_bytes = (gsize) size.area ();
  GBytes *storage = mocap::gst::allocBytes (mask_bytes);
  cv::Mat mask (size, CV_8U, const_cast<gpointer> (g_bytes_get_data (storage, NULL)));
  mask.setTo (0);

  const bool was_learned = model.learned ();
  mocap::SilhouetteSummary summary;
  if (was_learned) {
    model.classify (state->bgr, state->classes);
    /* the texture's reach is in pixels of the paper's 320-wide working resolution */
    mocap::MaskCleanupOptions cleanup = settings.cleanup;
    cleanup.texture_reach = (int) std::lround (kCleanupDefaults.texture_reach * size.width / 320.0);
    summary = mocap::extractSilhouette (state->classes, cleanup, mask);
    /* Adapt only where the cleaned silhouette is background too, so that a person whose clothes
     * the classifier missed in places is not blended into the background there. */
    state->classes.setTo ((int) mocap::PixelClass::kForeground, mask);
    model.adapt (state->bgr, state->classes);
  } else {
    model.addLearningFrame (state->bgr);
  }

  GstMocapSilhouetteMeta *meta = gst_buffer_add_mocap_silhouette_meta (frame->buffer, storage);
  meta->state = was_learned ? GST_MOCAP_SILHOUETTE_READY : GST_MOCAP_SILHOUETTE_LEARNING;
  mocap::gst::setPlane (meta->mask, mask);
  meta->person = GstMocapRect { summary.person.x, summary.person.y, summary.person.width,
    summary.person.height
  };
  meta->person_area = (guint) summary.person_area;
  meta->n_blobs = (guint) summary.n_blobs;
  meta->foreground_fraction = (gfloat) summary.foreground / (gfloat) size.area ();
  g_bytes_unref (storage);

  paint_output (frame, settings.output, mask, was_learned ? state->classes : cv::Mat ());

  if (!was_learned && model.learned ()) {
    GST_INFO_OBJECT (self, "background learnt from %d frames", settings.background.learn_frames);
    gst_element_post_message (GST_ELEMENT (self),
        gst_message_new_element (GST_OBJECT (self), gst_structure_new ("bgsubtract",
                "learned", G_TYPE_BOOLEAN, TRUE,
                "frames", G_TYPE_UINT, (guint) settings.background.learn_frames, NULL)));
  }
  return GST_FLOW_OK;
}

static GstFlowReturn
gst_bg_subtract_transform_ip (GstBaseTransform * trans, GstBuffer * buffer)
{
  if (!mocap::gst::checkFrame (GST_ELEMENT (trans), buffer, &GST_VIDEO_FILTER (trans)->in_info))
    return GST_FLOW_ERROR;
  return GST_BASE_TRANSFORM_CLASS (parent_class)->transform_ip (trans, buffer);
}

static void
gst_bg_subtract_finalize (GObject * object)
{
  GstBgSubtract *self = GST_BG_SUBTRACT (object);
  delete self->inner;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_bg_subtract_init (GstBgSubtract * self)
{
  self->inner = new Inner ();
}

static void
gst_bg_subtract_class_init (GstBgSubtractClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  GstVideoFilterClass *filter_class = GST_VIDEO_FILTER_CLASS (klass);
  const GParamFlags flags = (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS);
  const GParamFlags playing = (GParamFlags) (flags | GST_PARAM_MUTABLE_PLAYING);
  const GParamFlags ready = (GParamFlags) (flags | GST_PARAM_MUTABLE_READY);

  gobject_class->set_property = gst_bg_subtract_set_property;
  gobject_class->get_property = gst_bg_subtract_get_property;
  gobject_class->finalize = gst_bg_subtract_finalize;

  g_object_class_install_property (gobject_class, PROP_THRESHOLD,
      g_param_spec_double ("threshold", "Threshold",
          "Mahalanobis distance from the background's colour (and brightening) beyond which a "
          "pixel is foreground; lower finds more", 0.5, 100.0, kBackgroundDefaults.threshold,
          playing));
  g_object_class_install_property (gobject_class, PROP_SHADOW_MIN,
      g_param_spec_double ("shadow-min", "Darkest shadow",
          "Lowest brightness ratio (pixel / background) a shadow can have: darker pixels of "
          "the background's hue are foreground; 0 makes every darkening a shadow", 0.0, 1.0,
          kBackgroundDefaults.shadow_min, playing));
  g_object_class_install_property (gobject_class, PROP_TEXTURE_THRESHOLD,
      g_param_spec_double ("texture-threshold", "Texture threshold",
          "How many times the noise the brightness gradients must differ from the background's "
          "(scaled by the pixel's brightness, so shadows pass) for a pixel of the background's "
          "colour to join the person's silhouette it touches (a bald head over a path of the "
          "same colour); 0: colour only", 0.0, 1000.0, kBackgroundDefaults.texture_threshold,
          playing));
  g_object_class_install_property (gobject_class, PROP_LEARN_FRAMES,
      g_param_spec_uint ("learn-frames", "Learning frames",
          "Frames the background is learnt from (a per-pixel median; 230 kB each at 320x240)",
          1, MAX_LEARN_FRAMES, (guint) kBackgroundDefaults.learn_frames, playing));
  g_object_class_install_property (gobject_class, PROP_ADAPT_RATE,
      g_param_spec_double ("adapt-rate", "Adaptation rate",
          "Rate at which background pixels are blended into the model each frame "
          "(0: the background never changes)", 0.0, 1.0, kBackgroundDefaults.adapt_rate,
          playing));
  g_object_class_install_property (gobject_class, PROP_COMPENSATE_GAIN,
      g_param_spec_boolean ("compensate-gain", "Compensate gain",
          "Divide out a brightness change of the whole image (clouds, auto exposure)",
          kBackgroundDefaults.compensate_gain, playing));
  g_object_class_install_property (gobject_class, PROP_MIN_AREA,
      g_param_spec_uint ("min-area", "Minimum area",
          "Foreground blobs smaller than this many pixels of the working resolution are dropped",
          0, 1000000, (guint) kCleanupDefaults.min_area, playing));
  g_object_class_install_property (gobject_class, PROP_WORKING_WIDTH,
      g_param_spec_uint ("working-width", "Working width",
          "Width of the silhouette mask; its height follows the input's aspect ratio "
          "(320 gives the paper's 320x240 for 4:3 input); never more than the input width",
          16, 4096, DEFAULT_WORKING_WIDTH, ready));
  g_object_class_install_property (gobject_class, PROP_BACKGROUND_LOCATION,
      g_param_spec_string ("background-location", "Background image",
          "A PNG or JPEG picture of the empty scene to use as the background instead of "
          "learning it from the first frames", NULL, ready));
  g_object_class_install_property (gobject_class, PROP_OUTPUT,
      g_param_spec_enum ("output", "Output",
          "What the element outputs: the frame unchanged, the mask, or the frame with the "
          "foreground tinted", GST_TYPE_BG_SUBTRACT_OUTPUT, DEFAULT_OUTPUT, playing));

  /**
   * GstBgSubtract::relearn:
   *
   * Forgets the background and learns it again from the next frames (or from
   * #GstBgSubtract:background-location).
   */
  signals[SIGNAL_RELEARN] = g_signal_new_class_handler ("relearn",
      G_TYPE_FROM_CLASS (klass), (GSignalFlags) (G_SIGNAL_RUN_LAST | G_SIGNAL_ACTION),
      G_CALLBACK (gst_bg_subtract_relearn), NULL, NULL, NULL, G_TYPE_NONE, 0);

  gst_element_class_set_static_metadata (element_class,
      "Colour background subtraction", "Filter/Analyzer/Video",
      "Finds the person in front of a static background by chromaticity and brightness and "
      "attaches the silhouette mask as metadata",
      "gst-mocap developers");
  gst_element_class_add_static_metadata (element_class, "example",
      "gst-launch-1.0 mocapsrc ! bgsubtract output=tint ! videoconvert ! autovideosink");

  GstCaps *caps = gst_caps_from_string (MOCAP_VIDEO_CAPS);
  gst_element_class_add_pad_template (element_class,
      gst_pad_template_new ("sink", GST_PAD_SINK, GST_PAD_ALWAYS, caps));
  gst_element_class_add_pad_template (element_class,
      gst_pad_template_new ("src", GST_PAD_SRC, GST_PAD_ALWAYS, caps));
  gst_caps_unref (caps);

  trans_class->start = GST_DEBUG_FUNCPTR (gst_bg_subtract_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_bg_subtract_stop);
  filter_class->set_info = GST_DEBUG_FUNCPTR (gst_bg_subtract_set_info);
  trans_class->transform_ip = GST_DEBUG_FUNCPTR (gst_bg_subtract_transform_ip);
  filter_class->transform_frame_ip = GST_DEBUG_FUNCPTR (gst_bg_subtract_transform_frame_ip);

  gst_type_mark_as_plugin_api (GST_TYPE_BG_SUBTRACT_OUTPUT, (GstPluginAPIFlags) 0);
}
