#include "background/background_model.h"

#include <opencv2/imgproc.hpp>

#include "background/silhouette_mask.h"
#include "check_main.h"

using namespace mocap;

namespace {

const cv::Size kSize(160, 120);

// A scene of grass (top) and grey road (bottom) with some texture.
cv::Mat makeBackground() {
  cv::Mat bg(kSize, CV_8UC3);
  cv::RNG rng(7);
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x) {
      const int t = rng.uniform(-12, 12);
      if (y < kSize.height / 2)
        bg.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(40 + t),
                                           cv::saturate_cast<uchar>(150 + t),
                                           cv::saturate_cast<uchar>(70 + t));
      else
        bg.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(128 + t),
                                           cv::saturate_cast<uchar>(126 + t),
                                           cv::saturate_cast<uchar>(122 + t));
    }
  return bg;
}

// The scene as a camera sees it: sensor noise of σ = 2 on each channel.
cv::Mat withNoise(const cv::Mat& img, cv::RNG& rng) {
  cv::Mat noise(img.size(), CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 2);
  cv::Mat out;
  cv::Mat img16;
  img.convertTo(img16, CV_16SC3);
  cv::add(img16, noise, img16);
  img16.convertTo(out, CV_8UC3);
  return out;
}

BackgroundModel learnt(const cv::Mat& bg, cv::RNG& rng, BackgroundOptions options = {}) {
  options.learn_frames = 20;
  BackgroundModel model(kSize, options);
  for (int i = 0; i < options.learn_frames; ++i) model.addLearningFrame(withNoise(bg, rng));
  ck_assert(model.learned());
  return model;
}

double fraction(const cv::Mat& classes, const cv::Rect& r, PixelClass c) {
  cv::Mat hit;
  cv::compare(classes(r), static_cast<int>(c), hit, cv::CMP_EQ);
  return cv::countNonZero(hit) / static_cast<double>(r.area());
}

// Foreground fraction outside the given rectangles.
double falseForeground(const cv::Mat& classes, std::initializer_list<cv::Rect> objects) {
  cv::Mat fg;
  cv::compare(classes, static_cast<int>(PixelClass::kForeground), fg, cv::CMP_EQ);
  for (const cv::Rect& r : objects) fg(r).setTo(0);
  int others = kSize.area();
  for (const cv::Rect& r : objects) others -= r.area();
  return cv::countNonZero(fg) / static_cast<double>(others);
}

}  // namespace

START_TEST(test_separates_person_from_background_and_shadow) {
  cv::RNG rng(1);
  const cv::Mat bg = makeBackground();
  BackgroundModel model = learnt(bg, rng);

  cv::Mat scene = bg.clone();
  const cv::Rect shirt(20, 70, 20, 20);      // red shirt on the road: another hue
  const cv::Rect dark(50, 70, 20, 20);       // near-black trousers: the road's hue, much darker
  const cv::Rect bright(80, 70, 20, 20);     // white shirt: the road's hue, brighter
  const cv::Rect shadow(110, 40, 40, 40);    // a cast shadow over grass and road
  const cv::Rect green(20, 20, 20, 20);      // a green jacket on grass: the grass's hue, darker
  scene(shirt).setTo(cv::Scalar(40, 40, 200));
  scene(dark).setTo(cv::Scalar(35, 35, 33));
  scene(bright).setTo(cv::Scalar(225, 223, 220));
  scene(green).setTo(cv::Scalar(10, 45, 20));
  cv::Mat shaded;
  bg(shadow).convertTo(shaded, CV_8UC3, 0.6);
  shaded.copyTo(scene(shadow));

  cv::Mat classes;
  model.classify(withNoise(scene, rng), classes);
  ck_assert_msg(fraction(classes, shirt, PixelClass::kForeground) > 0.99, "red shirt");
  ck_assert_msg(fraction(classes, dark, PixelClass::kForeground) > 0.99, "dark trousers");
  ck_assert_msg(fraction(classes, bright, PixelClass::kForeground) > 0.99, "white shirt");
  ck_assert_msg(fraction(classes, green, PixelClass::kForeground) > 0.99, "green jacket");
  const double shadow_fg = fraction(classes, shadow, PixelClass::kForeground);
  ck_assert_msg(shadow_fg < 0.01, "shadow taken for foreground: %.3f", shadow_fg);
  ck_assert_msg(fraction(classes, shadow, PixelClass::kShadow) > 0.95, "shadow not labelled");
  const double false_fg = falseForeground(classes, {shirt, dark, bright, green, shadow});
  ck_assert_msg(false_fg < 0.005, "background taken for foreground: %.4f", false_fg);
}
END_TEST

// Chromaticity alone (the paper's model) misses the dark trousers: our brightness term is what
// finds them. Shows that the test above can fail.
START_TEST(test_chromaticity_alone_misses_same_hue_clothes) {
  cv::RNG rng(2);
  const cv::Mat bg = makeBackground();
  BackgroundOptions options;
  options.shadow_min = 0.0;  // every darkening is a shadow
  BackgroundModel model = learnt(bg, rng, options);
  cv::Mat scene = bg.clone();
  const cv::Rect dark(50, 70, 20, 20);
  scene(dark).setTo(cv::Scalar(35, 35, 33));
  cv::Mat classes;
  model.classify(withNoise(scene, rng), classes);
  ck_assert(fraction(classes, dark, PixelClass::kForeground) < 0.2);
}
END_TEST

// A beige gravel path: grain a pixel or two across (as a lens renders it), σ = 8 levels: the
// path behind the head in mocapsrc's street has a median |∇S| of 35 levels a pixel, this ~30.
cv::Mat makeGravel() {
  cv::Mat grain(kSize, CV_32F);
  cv::RNG rng(11);
  rng.fill(grain, cv::RNG::NORMAL, 0, 1);
  cv::GaussianBlur(grain, grain, cv::Size(0, 0), 0.8);
  cv::Scalar mean, sd;
  cv::meanStdDev(grain, mean, sd);
  grain *= 8.0 / sd[0];
  cv::Mat bg(kSize, CV_8UC3);
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x) {
      const float t = grain.at<float>(y, x);
      bg.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(122 + t),
                                         cv::saturate_cast<uchar>(150 + t),
                                         cv::saturate_cast<uchar>(180 + t));
    }
  return bg;
}

// A bald head of exactly the path's colour, above a red shirt: colour cannot see it, but it hides
// the path's grain. Shaded like a sphere (brighter in the middle), as a rendered head is.
cv::Mat sceneWithCamouflagedHead(const cv::Mat& bg, const cv::Rect& shirt, const cv::Rect& head,
                                 const cv::Rect& patch) {
  cv::Mat scene = bg.clone();
  scene(shirt).setTo(cv::Scalar(40, 40, 200));
  for (const cv::Rect& r : {head, patch})
    for (int y = r.y; y < r.br().y; ++y)
      for (int x = r.x; x < r.br().x; ++x) {
        const double u = (x - r.x - r.width / 2.0) / r.width;
        const double v = (y - r.y - r.height / 2.0) / r.height;
        const double shade = 1.04 - 0.16 * (u * u + v * v);
        scene.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(122 * shade),
                                              cv::saturate_cast<uchar>(150 * shade),
                                              cv::saturate_cast<uchar>(180 * shade));
      }
  return scene;
}

double maskFraction(const cv::Mat& mask, const cv::Rect& r) {
  return cv::countNonZero(mask(r)) / static_cast<double>(r.area());
}

START_TEST(test_texture_finds_the_camouflaged_head) {
  cv::RNG rng(9);
  const cv::Mat bg = makeGravel();
  const cv::Rect shirt(40, 85, 20, 30), head(43, 71, 14, 14);
  const cv::Rect patch(110, 75, 14, 14);  // the same smooth patch, touching nothing
  const cv::Mat scene = withNoise(sceneWithCamouflagedHead(bg, shirt, head, patch), rng);

  BackgroundModel model = learnt(bg, rng);
  cv::Mat classes, mask;
  model.classify(scene, classes);
  const SilhouetteSummary with_texture = extractSilhouette(classes, MaskCleanupOptions(), mask);
  const double found = maskFraction(mask, head);
  // The top of the head is what sets the body's scale; the grain is found in most, not all, of
  // it (a pixel whose gravel happens to be flat shows no change).
  ck_assert_msg(found > 0.6, "head in the silhouette: %.2f", found);
  ck_assert_msg(with_texture.person.y <= head.y + 1, "silhouette starts at %d, the head at %d",
                with_texture.person.y, head.y);
  ck_assert_msg(maskFraction(mask, shirt) > 0.99, "shirt");
  ck_assert_msg(maskFraction(mask, patch) == 0.0, "texture alone made a silhouette");
  // No more than the head: the ring the gradient puts around every outline is not kept.
  cv::Mat outside = mask.clone();
  outside(shirt).setTo(0);
  outside(head).setTo(0);
  ck_assert_msg(cv::countNonZero(outside) < 20, "silhouette beyond the person: %d px",
                cv::countNonZero(outside));

  // Colour alone loses most of the head: what the test above checks is the texture test's.
  BackgroundOptions colour_only;
  colour_only.texture_threshold = 0.0;
  BackgroundModel colour = learnt(bg, rng, colour_only);
  colour.classify(scene, classes);
  const SilhouetteSummary colour_only_summary = extractSilhouette(classes, MaskCleanupOptions(), mask);
  ck_assert_msg(maskFraction(mask, head) < 0.2, "colour alone found the head: %.2f",
                maskFraction(mask, head));
  ck_assert_int_gt(colour_only_summary.person.y, head.y + 8);
}
END_TEST

// A bush whose leaves move in the wind: a fixed pattern of leaves and gaps, shifted by up to two
// pixels and brightened or darkened a little every frame, in `bush` of the grass-and-road scene.
cv::Mat withWindInBush(const cv::Mat& bg, const cv::Rect& bush, cv::RNG& rng) {
  static const cv::Mat leaves = [] {
    cv::Mat l(kSize.height + 8, kSize.width + 8, CV_32F);
    cv::RNG pattern(21);
    pattern.fill(l, cv::RNG::NORMAL, 0, 1);
    cv::GaussianBlur(l, l, cv::Size(0, 0), 1.2);
    cv::Scalar mean, sd;
    cv::meanStdDev(l, mean, sd);
    return cv::Mat((l - mean[0]) * (30.0 / sd[0]));
  }();
  cv::Mat frame = bg.clone();
  const int dx = rng.uniform(0, 5), dy = rng.uniform(0, 5);
  const double light = rng.uniform(0.9, 1.1);
  for (int y = bush.y; y < bush.br().y; ++y)
    for (int x = bush.x; x < bush.br().x; ++x) {
      const float t = leaves.at<float>(y + dy, x + dx);
      frame.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(light * (30 + 0.4 * t)),
                                            cv::saturate_cast<uchar>(light * (110 + t)),
                                            cv::saturate_cast<uchar>(light * (50 + 0.5 * t)));
    }
  return frame;
}

// Moving texture in the background (leaves in the wind, also while the model learns) next to a
// person: learnt as the background's own variation, it makes no silhouette of its own, and the
// texture test does not grow the person's silhouette into it.
START_TEST(test_moving_leaves_beside_a_person) {
  cv::RNG rng(13);
  const cv::Mat bg = makeBackground();
  const cv::Rect bush(84, 20, 50, 60), person(64, 30, 20, 70);  // the person's side touches it
  BackgroundOptions options;
  options.learn_frames = 30;
  BackgroundModel model(kSize, options);
  for (int i = 0; i < options.learn_frames; ++i) model.addLearningFrame(withNoise(withWindInBush(bg, bush, rng), rng));
  ck_assert(model.learned());
  cv::Mat classes, mask;
  for (int i = 0; i < 10; ++i) {
    model.classify(withNoise(withWindInBush(bg, bush, rng), rng), classes);
    const SilhouetteSummary empty = extractSilhouette(classes, MaskCleanupOptions(), mask);
    ck_assert_msg(empty.person.area() == 0 && cv::countNonZero(mask) == 0,
                  "frame %d: the leaves made a silhouette of %d px", i, cv::countNonZero(mask));
  }
  int worst = 0;
  for (int i = 0; i < 10; ++i) {
    cv::Mat scene = withWindInBush(bg, bush, rng);
    scene(person).setTo(cv::Scalar(60, 20, 180));
    model.classify(withNoise(scene, rng), classes);
    extractSilhouette(classes, MaskCleanupOptions(), mask);
    ck_assert_msg(maskFraction(mask, person) > 0.97, "frame %d: person %.2f", i, maskFraction(mask, person));
    cv::Mat beyond = mask(bush).clone();
    worst = std::max(worst, cv::countNonZero(beyond));
  }
  // 2 px at the default threshold (12); it is the threshold against the leaves' learnt variation
  // that keeps them out: at texture-threshold 3 the silhouette takes 23 px of the bush, at 1
  // 452 px (all the reach allows along the person's side)
  ck_assert_msg(worst <= 20, "the silhouette took %d px of the bush", worst);
}
END_TEST

START_TEST(test_learning_ignores_people_walking_through) {
  cv::RNG rng(3);
  const cv::Mat bg = makeBackground();
  BackgroundOptions options;
  options.learn_frames = 25;
  BackgroundModel model(kSize, options);
  // A person 16 px wide walks 6 px a frame across the whole scene while the model learns:
  // no pixel is covered in more than 3 of the 25 frames.
  for (int i = 0; i < options.learn_frames; ++i) {
    cv::Mat frame = bg.clone();
    cv::rectangle(frame, cv::Rect(i * 6 - 8, 30, 16, 70), cv::Scalar(60, 20, 180), cv::FILLED);
    model.addLearningFrame(withNoise(frame, rng));
  }
  ck_assert(model.learned());
  cv::Mat classes;
  model.classify(withNoise(bg, rng), classes);
  const double false_fg = falseForeground(classes, {});
  ck_assert_msg(false_fg < 0.005, "the walker was learnt into the background: %.4f", false_fg);

  cv::Mat scene = bg.clone();
  const cv::Rect person(60, 30, 16, 70);
  scene(person).setTo(cv::Scalar(60, 20, 180));
  model.classify(withNoise(scene, rng), classes);
  ck_assert(fraction(classes, person, PixelClass::kForeground) > 0.99);
}
END_TEST

START_TEST(test_global_brightness_change_is_not_foreground) {
  cv::RNG rng(4);
  const cv::Mat bg = makeBackground();
  cv::Mat brighter;
  bg.convertTo(brighter, CV_8UC3, 1.2);

  BackgroundModel model = learnt(bg, rng);
  cv::Mat classes;
  model.classify(withNoise(brighter, rng), classes);
  ck_assert_msg(falseForeground(classes, {}) < 0.01, "gain not compensated: %.3f",
                falseForeground(classes, {}));
  ck_assert(model.lastGain() > 1.15 && model.lastGain() < 1.25);

  BackgroundOptions fixed;
  fixed.compensate_gain = false;
  BackgroundModel plain = learnt(bg, rng, fixed);
  plain.classify(withNoise(brighter, rng), classes);
  ck_assert(falseForeground(classes, {}) > 0.5);
}
END_TEST

START_TEST(test_learn_from_one_image) {
  cv::RNG rng(5);
  const cv::Mat bg = makeBackground();
  BackgroundModel model(kSize, BackgroundOptions{});
  model.learnFromImage(bg);
  ck_assert(model.learned());
  cv::Mat scene = bg.clone();
  const cv::Rect person(60, 30, 16, 70);
  scene(person).setTo(cv::Scalar(60, 20, 180));
  cv::Mat classes;
  model.classify(withNoise(scene, rng), classes);
  ck_assert(fraction(classes, person, PixelClass::kForeground) > 0.99);
  ck_assert(falseForeground(classes, {person}) < 0.01);
}
END_TEST

START_TEST(test_adapts_to_background_but_not_to_a_still_person) {
  cv::RNG rng(6);
  const cv::Mat bg = makeBackground();
  BackgroundOptions options;
  options.adapt_rate = 0.05;
  BackgroundModel model = learnt(bg, rng, options);

  // The road slowly turns warmer (a lamp), and a person stands still on it.
  const cv::Rect road(0, 60, 160, 60);
  const cv::Rect person(60, 70, 16, 40);
  cv::Mat classes;
  cv::Mat scene = bg.clone();
  for (int i = 0; i < 120; ++i) {
    const double k = std::min(1.0, i / 60.0);
    cv::Mat warm;
    bg(road).convertTo(warm, CV_8UC3);
    cv::add(warm, cv::Scalar(-8 * k, 0, 14 * k), warm);
    warm.copyTo(scene(road));
    scene(person).setTo(cv::Scalar(60, 20, 180));
    model.classify(withNoise(scene, rng), classes);
    model.adapt(withNoise(scene, rng), classes);
  }
  ck_assert(fraction(classes, person, PixelClass::kForeground) > 0.99);
  ck_assert_msg(falseForeground(classes, {person}) < 0.01, "did not adapt: %.3f",
                falseForeground(classes, {person}));

  // Frozen, the same change stays foreground.
  BackgroundOptions frozen;
  frozen.adapt_rate = 0.0;
  BackgroundModel still = learnt(bg, rng, frozen);
  still.classify(withNoise(scene, rng), classes);
  ck_assert(fraction(classes, road, PixelClass::kForeground) > 0.5);
}
END_TEST

// A dark scene where the only well-lit background is where a bright object stood while the
// model learnt: when the object leaves, that must not read as the whole scene going dark.
START_TEST(test_dark_scene_gain_stays_sane) {
  cv::RNG rng(8);
  const cv::Mat black(kSize, CV_8UC3, cv::Scalar(0, 0, 0));
  BackgroundOptions options;
  options.learn_frames = 10;
  BackgroundModel model(kSize, options);
  const cv::Rect parked(20, 20, 30, 30), moved(100, 60, 30, 30);
  for (int i = 0; i < options.learn_frames; ++i) {
    cv::Mat frame = black.clone();
    frame(parked).setTo(cv::Scalar(250, 250, 250));
    model.addLearningFrame(withNoise(frame, rng));
  }
  cv::Mat scene = black.clone();
  scene(moved).setTo(cv::Scalar(250, 250, 250));
  cv::Mat classes;
  model.classify(withNoise(scene, rng), classes);
  ck_assert_msg(model.lastGain() == 1.0, "gain %.3f from a handful of pixels", model.lastGain());
  ck_assert(fraction(classes, moved, PixelClass::kForeground) > 0.99);
  ck_assert(falseForeground(classes, {moved, parked}) < 0.005);
}
END_TEST

START_TEST(test_rejects_bad_options) {
  BackgroundOptions bad;
  bad.threshold = -1;
  ck_assert(!bad.Check());
  bool thrown = false;
  try {
    BackgroundModel model(kSize, bad);
  } catch (const std::invalid_argument&) {
    thrown = true;
  }
  ck_assert(thrown);
}
END_TEST

static Suite* background_suite(void) {
  Suite* s = suite_create("background");
  TCase* tc = tcase_create("model");
  tcase_add_test(tc, test_separates_person_from_background_and_shadow);
  tcase_add_test(tc, test_chromaticity_alone_misses_same_hue_clothes);
  tcase_add_test(tc, test_learning_ignores_people_walking_through);
  tcase_add_test(tc, test_moving_leaves_beside_a_person);
  tcase_add_test(tc, test_global_brightness_change_is_not_foreground);
  tcase_add_test(tc, test_learn_from_one_image);
  tcase_add_test(tc, test_adapts_to_background_but_not_to_a_still_person);
  tcase_add_test(tc, test_dark_scene_gain_stays_sane);
  tcase_add_test(tc, test_rejects_bad_options);
  tcase_add_test(tc, test_texture_finds_the_camouflaged_head);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(background_suite)
