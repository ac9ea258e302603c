// The OpenCV reference of the edge-fit benchmark (opencv_ref.h).
#include "opencv_ref.h"

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

extern "C" void lindy_bench_opencv_single_thread(void) { cv::setNumThreads(0); }

extern "C" int lindy_bench_opencv_fit(const uint8_t *pixels, int w, int h, const double pred[2][3], double range_px,
                                      double lines[2][4])
{
    try {
        const cv::Mat img(h, w, CV_8UC1, const_cast<uint8_t *>(pixels));
        cv::Mat edges;
        cv::Canny(img, edges, 50.0, 150.0);
        std::vector<cv::Point> pts;
        cv::findNonZero(edges, pts);
        std::vector<cv::Point2f> side[2];
        for (const cv::Point &p : pts) {
            double best = range_px;
            int k = -1;
            for (int s = 0; s < 2; s++) {
                const double d = std::fabs(pred[s][0] * p.x + pred[s][1] * p.y + pred[s][2]);
                if (d < best) { best = d; k = s; }
            }
            if (k >= 0) side[k].push_back(cv::Point2f((float)p.x, (float)p.y));
        }
        int fitted = 0;
        for (int s = 0; s < 2; s++) {
            if (side[s].size() < 2) continue;
            cv::Vec4f l;
            cv::fitLine(side[s], l, cv::DIST_HUBER, 0.0, 0.01, 0.01);
            for (int i = 0; i < 4; i++) lines[s][i] = l[i];
            fitted++;
        }
        return fitted;
    } catch (const cv::Exception &) {
        return -1;
    }
}
