// Renders a gallery of bodies and poses for the docs: body_gallery OUTPUT.png
//
// Rows: five of the 30 body sizes; columns: the rest pose and three moments of the jumping
// jacks clip (13_29), each seen by the default camera, as mocapsrc shows them.
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mocap/retarget.h"
#include "synth/scene.h"
#include "util/data_path.h"

using namespace mocap;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTPUT.png\n", argv[0]);
    return 2;
  }
  const std::vector<std::string> bodies = {"A5", "A7", "9AR", "11BR", "boy110"};
  const std::vector<double> times = {-1.0, 3.2, 3.5, 21.0};  // -1: the rest pose
  const cv::Size tile(200, 240);
  const Camera camera = Camera::standard(320, 240);
  Renderer renderer;
  BodyModelLoader loader;
  cv::Mat gallery(tile.height * static_cast<int>(bodies.size()),
                  tile.width * static_cast<int>(times.size()), CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t b = 0; b < bodies.size(); ++b) {
    BodyModel body = loader.load(bodies[b]);
    Motion clip = loadMotion(dataPath("motions/cmu/13_29.bvh"), body.skeleton);
    Motion rest;
    rest.frame_time = 1.0;
    rest.poses = {Pose::rest(body.skeleton)};
    SyntheticScene moving(body, clip, cv::Mat(3, 4, CV_8UC3, cv::Scalar(236, 236, 236)), {});
    SyntheticScene still(body, rest, cv::Mat(3, 4, CV_8UC3, cv::Scalar(236, 236, 236)), {});
    for (size_t t = 0; t < times.size(); ++t) {
      cv::Mat rgb;
      SceneTruth truth;
      SyntheticScene& scene = times[t] < 0 ? still : moving;
      scene.render(times[t] < 0 ? 0.0 : times[t], 0, camera, renderer, rgb, truth);
      cv::Mat bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      bgr(cv::Rect((320 - tile.width) / 2, 0, tile.width, tile.height))
          .copyTo(gallery(cv::Rect(static_cast<int>(t) * tile.width,
                                   static_cast<int>(b) * tile.height, tile.width, tile.height)));
    }
    cv::putText(gallery, body.size.name + " (" + std::to_string(static_cast<int>(body.size.height_cm)) + " cm)",
                cv::Point(6, static_cast<int>(b) * tile.height + 18), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  }
  if (!cv::imwrite(argv[1], gallery)) {
    std::fprintf(stderr, "cannot write %s\n", argv[1]);
    return 1;
  }
  std::printf("wrote %s\n", argv[1]);
  return 0;
}
