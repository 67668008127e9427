// Opacity correction for a ray step: a transfer-function opacity `alpha` is the opacity of a
// reference length of material; a step of `ratio` reference lengths has
//   alpha' = 1 - (1 - alpha)^ratio = -expm1(ratio * log1p(-alpha)).
// Written with pow() this loses everything for tiny ratios (1 - pow(0.5, 1e-4): the pow result
// sits within a few float steps of 1) and for tiny alphas (1 - 1e-6 is not representable
// closely enough in float). GLSL has neither log1p nor expm1, and its log() and exp() are only
// accurate to an absolute 2^-21 near 1, so both are evaluated here by series where it matters:
// the result is accurate to a few float ulps for ratios from 1e-4 to 1e4 (tests/gl/test_volume.cpp
// checks it against a double-precision formula on the GPU).
//
// Steps go through the optical depth tau = ratio * -log1p(-alpha), which several volumes in one
// step add up; alpha' = -expm1(-tau).

// Optical depth of an opaque step; large enough that exp(-depth) is 0, small enough that sums
// of a few stay finite.
const float kOpaqueOpticalDepth = 1.0e30;

// log(1 + x) for x >= -1 (-kOpaqueOpticalDepth at -1).
float log1pSeries(float x) {
    if (x <= -1.0) return -kOpaqueOpticalDepth;
    if (x >= -0.5 && x <= 0.5) {
        // log1p(x) = 2 atanh(s), s = x / (2 + x), |s| <= 1/3: the series to s^15 leaves a
        // relative error below 1.5e-9.
        float s = x / (2.0 + x);
        float s2 = s * s;
        float p = 1.0 / 15.0;
        p = p * s2 + 1.0 / 13.0;
        p = p * s2 + 1.0 / 11.0;
        p = p * s2 + 1.0 / 9.0;
        p = p * s2 + 1.0 / 7.0;
        p = p * s2 + 1.0 / 5.0;
        p = p * s2 + 1.0 / 3.0;
        p = p * s2 + 1.0;
        return 2.0 * s * p;
    }
    // Here 1 + x is exact for x < -0.5 (Sterbenz) and log's argument is away from 1.
    return log(1.0 + x);
}

// exp(y) - 1.
float expm1Series(float y) {
    if (abs(y) < 0.5) {
        // Taylor series to y^10 / 10!: relative error below 3e-10 for |y| < 0.5.
        float p = 1.0 + y / 10.0;
        p = 1.0 + y / 9.0 * p;
        p = 1.0 + y / 8.0 * p;
        p = 1.0 + y / 7.0 * p;
        p = 1.0 + y / 6.0 * p;
        p = 1.0 + y / 5.0 * p;
        p = 1.0 + y / 4.0 * p;
        p = 1.0 + y / 3.0 * p;
        p = 1.0 + y / 2.0 * p;
        return y * p;
    }
    return exp(y) - 1.0;
}

// Optical depth of a step of `ratio` reference lengths through material of opacity `alpha`
// per reference length.
float opticalDepth(float alpha, float ratio) {
    if (alpha <= 0.0 || ratio <= 0.0) return 0.0;
    if (alpha >= 1.0) return kOpaqueOpticalDepth;
    return min(ratio * -log1pSeries(-alpha), kOpaqueOpticalDepth);
}

float alphaFromOpticalDepth(float tau) {
    // exp(-88) is below float's smallest normal number.
    if (tau >= 88.0) return 1.0;
    return -expm1Series(-tau);
}

// 1 - (1 - alpha)^ratio.
float correctOpacity(float alpha, float ratio) {
    return alphaFromOpticalDepth(opticalDepth(alpha, ratio));
}
