// Per-pixel median of every frame of the vtest video: a picture of the empty scene.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
int main(int argc, char** argv) {
  std::vector<cv::Mat> frames;
  for (int i = 1; i < argc - 1; ++i) {
    cv::VideoCapture cap(argv[i]);
    cv::Mat f;
    while (cap.read(f)) frames.push_back(f.clone());
  }
  const int n = frames.size();
  cv::Mat out(frames[0].size(), CV_8UC3);
  std::vector<uchar> v(n);
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x)
      for (int c = 0; c < 3; ++c) {
        for (int i = 0; i < n; ++i) v[i] = frames[i].at<cv::Vec3b>(y, x)[c];
        std::nth_element(v.begin(), v.begin() + n / 2, v.end());
        out.at<cv::Vec3b>(y, x)[c] = v[n / 2];
      }
  cv::imwrite(argv[argc - 1], out);
  printf("%d frames -> %s\n", n, argv[argc - 1]);
}
