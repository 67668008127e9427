// Compares two images as the data-parallel tests need it (tests/mpi/test_mpi_data.sh):
//   strata_image_compare A B MAX MEAN FRACTION
// reads both (premultiplied linear RGBA; EXR as stored), and fails (exit 1) when the largest
// per-channel difference is above MAX, the mean over every channel of every pixel above MEAN,
// or the fraction of pixels differing by more than 1e-4 in any channel (a fortieth of an 8-bit
// step) above FRACTION. Prints
// the three figures and the worst pixel (x, y, channel, both values) either way.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "io/image_io.h"

int main(int argc, char** argv) {
    if (argc != 6) {
        std::fprintf(stderr, "usage: strata_image_compare A B MAX MEAN FRACTION\n");
        return 2;
    }
    try {
        const strata::Image a = strata::readImage(argv[1], "strata_image_compare");
        const strata::Image b = strata::readImage(argv[2], "strata_image_compare");
        if (a.width != b.width || a.height != b.height) {
            std::fprintf(stderr, "strata_image_compare: %s is %dx%d, %s is %dx%d\n", argv[1],
                         a.width, a.height, argv[2], b.width, b.height);
            return 1;
        }
        const double maxBound = std::atof(argv[3]), meanBound = std::atof(argv[4]),
                     fractionBound = std::atof(argv[5]);
        double worst = 0.0, sum = 0.0;
        std::size_t worstPixel = 0, differing = 0;
        int worstChannel = 0;
        for (std::size_t p = 0; p < a.color.size(); ++p) {
            bool differs = false;
            for (int c = 0; c < 4; ++c) {
                const double d = std::abs(double(a.color[p][c]) - double(b.color[p][c]));
                sum += d;
                differs = differs || d > 1e-4;
                if (d > worst) {
                    worst = d;
                    worstPixel = p;
                    worstChannel = c;
                }
            }
            differing += differs ? 1 : 0;
        }
        const double mean = sum / (4.0 * double(a.color.size()));
        const double fraction = double(differing) / double(a.color.size());
        std::printf(
            "max %.6f (pixel %zu, %zu channel %d: %.6f vs %.6f), mean %.2e, %zu pixels "
            "(%.3f %%) differ by more than 1e-4\n",
            worst, worstPixel % std::size_t(a.width), worstPixel / std::size_t(a.width),
            worstChannel, double(a.color[worstPixel][worstChannel]),
            double(b.color[worstPixel][worstChannel]), mean, differing, 100.0 * fraction);
        if (worst > maxBound || mean > meanBound || fraction > fractionBound) {
            std::printf("over the bounds: max %g, mean %g, fraction %g\n", maxBound, meanBound,
                        fractionBound);
            return 1;
        }
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
}
