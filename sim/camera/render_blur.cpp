// Optical blur of the emulated camera: the OpenCV Gaussian filter behind a C
// function, so render.c stays C11.
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

extern "C" {
#include "camera/render.h"
}

extern "C" int lindy_cam_blur_f32(const float *src, float *dst, int w, int h, double sigma)
{
    if (!src || !dst || w <= 0 || h <= 0 || !(sigma > 0.0)) return -1;
    try {
        // Headers over the caller's buffers: dst already has the size and
        // type, so OpenCV writes into it instead of allocating an output.
        const cv::Mat s(h, w, CV_32F, const_cast<float *>(src));
        cv::Mat d(h, w, CV_32F, dst);
        const int k = 2 * static_cast<int>(std::ceil(3.0 * sigma)) + 1;
        cv::GaussianBlur(s, d, cv::Size(k, k), sigma, sigma, cv::BORDER_REPLICATE);
        return d.data == reinterpret_cast<uchar *>(dst) ? 0 : -1;
    } catch (const cv::Exception &) {
        return -1;
    }
}
