#include <gtest/gtest.h>

#include "core/property.h"
#include "data/data_properties.h"

namespace strata {
namespace {

// Every bad value gives a message that starts with where it was and says what was wrong.
struct BadValue {
    const char* name;
    std::function<void()> set;
    const char* message;
};

class PropertyErrors : public ::testing::TestWithParam<BadValue> {};

TEST_P(PropertyErrors, MessageText) {
    try {
        GetParam().set();
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), GetParam().message);
    }
}

FloatProperty opacity("opacity", "Opacity", 1.0, 0.0, 1.0);
IntProperty depth("maxDepth", "Max depth", 16, 1, 256);
FloatVec3Property color("color", "Colour", {1, 1, 1}, {0, 0, 0}, {1, 1, 1});
OptionProperty layout("layout", "Layout", {"linkedList", "pagedList"}, "linkedList");
BoolProperty flag("sort", "Sort", true);
CameraProperty camera("camera", "Camera", Camera{});
TransferFunctionProperty tf("tf", "TF",
                            TransferFunction{{0, 1}, {{0.0, {0, 0, 0, 0}}, {1.0, {1, 1, 1, 1}}}});

INSTANTIATE_TEST_SUITE_P(
    Properties, PropertyErrors,
    ::testing::Values(
        BadValue{"FloatOutOfRange", [] { opacity.setJson(1.5, "p.opacity"); },
                 "p.opacity: 1.5 is out of range [0, 1]"},
        BadValue{"FloatWrongType", [] { opacity.setJson("high", "p.opacity"); },
                 "p.opacity: expected a number, got string \"high\""},
        BadValue{"IntNotInteger", [] { depth.setJson(3.5, "p.maxDepth"); },
                 "p.maxDepth: expected an integer, got number 3.5"},
        BadValue{"IntOutOfRange", [] { depth.setJson(0, "p.maxDepth"); },
                 "p.maxDepth: 0 is out of range [1, 256]"},
        BadValue{"VecWrongLength",
                 [] {
                     color.setJson(Json::array({1, 0}), "p.color");
                 },
                 "p.color: expected an array of 3 numbers, got array [1,0]"},
        BadValue{"VecComponentType",
                 [] {
                     color.setJson(Json::array({1, "x", 0}), "p.color");
                 },
                 "p.color[1]: expected a number, got string \"x\""},
        BadValue{"VecOutOfRange",
                 [] {
                     color.setJson(Json::array({1, 2, 0}), "p.color");
                 },
                 "p.color: [1, 2, 0] is out of range [0, 1] for each component"},
        BadValue{"OptionUnknown", [] { layout.setJson("linked", "p.layout"); },
                 "p.layout: 'linked' is not one of linkedList, pagedList"},
        BadValue{"BoolWrongType", [] { flag.setJson(1, "p.sort"); },
                 "p.sort: expected true or false, got number 1"},
        BadValue{"CameraUnknownKey",
                 [] {
                     camera.setJson(Json{{"form", {0, 0, 1}}}, "p.camera");
                 },
                 "p.camera: unknown camera key 'form' (did you mean: from?) (allowed: "
                 "projection, from, to, up, fovY, height, near, far)"},
        BadValue{"CameraDegenerate",
                 [] {
                     camera.setJson(Json{{"from", {0, 0, 0}}, {"to", {0, 0, 0}}}, "p.camera");
                 },
                 "p.camera: camera 'from' and 'to' are the same point"},
        BadValue{"TransferFunctionNoPoints",
                 [] {
                     tf.setJson(Json{{"range", {0, 1}}, {"points", Json::array()}}, "p.tf");
                 },
                 "p.tf: transfer function has no points"},
        BadValue{"TransferFunctionInverted",
                 [] {
                     tf.setJson(Json{{"range", {1, 0}}, {"points", {{0, 0, 0, 0, 0}}}}, "p.tf");
                 },
                 "p.tf: transfer function range [1, 0] is empty or inverted"},
        BadValue{"TransferFunctionPointShape",
                 [] {
                     tf.setJson(Json{{"range", {0, 1}}, {"points", {{0, 0, 0}}}}, "p.tf");
                 },
                 "p.tf.points[0]: expected [value, r, g, b, a], got array [0,0,0]"}),
    [](const auto& row) { return std::string(row.param.name); });

TEST(Property, ValuesRoundTripThroughJson) {
    FloatProperty p("x", "X", 0.25, 0.0, 1.0);
    EXPECT_TRUE(p.isDefault());
    p.setJson(0.1, "x");
    EXPECT_FALSE(p.isDefault());
    EXPECT_EQ(p.toJson().dump(), "0.1");
    p.resetToDefault();
    EXPECT_TRUE(p.isDefault());

    CameraProperty c("camera", "Camera", Camera{});
    Camera changed;
    changed.from = {1, 2, 3};
    changed.fovY = 45;
    c.set(changed);
    CameraProperty d("camera", "Camera", Camera{});
    d.setJson(c.toJson(), "camera");
    EXPECT_EQ(d.get(), changed);
}

TEST(Property, ObserversSeeChanges) {
    IntProperty p("n", "N", 1, 0, 10);
    int seen = 0;
    const int handle = p.addObserver([&](const Property&) { ++seen; });
    p.set(2);
    p.set(2);  // unchanged: no notification
    EXPECT_EQ(seen, 1);
    p.removeObserver(handle);
    p.set(3);
    EXPECT_EQ(seen, 1);
}

TEST(Property, DescribeHasRangeAndOptions) {
    const Json d = depth.describe();
    EXPECT_EQ(d["type"], "int");
    EXPECT_EQ(d["min"], 1);
    EXPECT_EQ(d["max"], 256);
    EXPECT_EQ(layout.describe()["options"].size(), 2u);
}

// An enum-backed option is an option to everything outside the code (saved and set by name,
// described with its options) and an enum inside it.
TEST(Property, EnumPropertyIsAnOptionReadAsAnEnum) {
    enum class Kernel { Box, Hann, Gauss };
    EnumProperty<Kernel> kernel(
        "kernel", "Kernel",
        {{Kernel::Box, "box"}, {Kernel::Hann, "hann"}, {Kernel::Gauss, "gauss"}}, Kernel::Hann,
        "weights");
    EXPECT_EQ(kernel.value(), Kernel::Hann);
    EXPECT_EQ(kernel.get(), "hann");
    EXPECT_EQ(kernel.defaultJson(), "hann");
    const Json d = kernel.describe();
    EXPECT_EQ(d["type"], "option");
    EXPECT_EQ(d["options"], Json::array({"box", "hann", "gauss"}));
    int seen = 0;
    kernel.addObserver([&](const Property&) { ++seen; });
    kernel.setJson("gauss", "workspace.json: processors[0].properties.kernel");
    EXPECT_EQ(kernel.value(), Kernel::Gauss);
    EXPECT_EQ(kernel.index(), 2u);
    kernel.setValue(Kernel::Box);
    EXPECT_EQ(kernel.toJson(), "box");
    EXPECT_EQ(seen, 2);
    try {
        kernel.setJson("Box", "--set k.kernel");
        FAIL() << "expected Error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "--set k.kernel: 'Box' is not one of box, hann, gauss");
    }
    EXPECT_EQ(kernel.value(), Kernel::Box);
    kernel.resetToDefault();
    EXPECT_EQ(kernel.value(), Kernel::Hann);
    EXPECT_THROW(EnumProperty<Kernel>("k", "K", {{Kernel::Box, "box"}}, Kernel::Hann),
                 std::logic_error);
}

TEST(TransferFunction, SamplesPiecewiseLinear) {
    TransferFunction t{{0, 10}, {{2.0, {0, 0, 0, 0}}, {6.0, {1, 0.5, 0, 1}}}};
    EXPECT_EQ(t.sample(0.0), glm::dvec4(0, 0, 0, 0));
    EXPECT_EQ(t.sample(4.0), glm::dvec4(0.5, 0.25, 0, 0.5));
    EXPECT_EQ(t.sample(9.0), glm::dvec4(1, 0.5, 0, 1));
    const auto table = t.table(11);
    EXPECT_FLOAT_EQ(table[4].a, 0.5f);
}

TEST(Camera, OrbitKeepsDistanceAndUpOrthogonal) {
    Camera c;
    c.from = {0, 0, 10};
    c.orbit(90, 0);
    EXPECT_NEAR(c.from.x, 10.0, 1e-9);
    EXPECT_NEAR(c.from.z, 0.0, 1e-9);
    c.orbit(0, 30);
    EXPECT_NEAR(glm::length(c.from - c.to), 10.0, 1e-9);
    EXPECT_NEAR(glm::dot(c.up, c.direction()), 0.0, 1e-9);
}

}  // namespace
}  // namespace strata
