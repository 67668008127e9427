// The real files of ../shared/data read by Strata and by VTK's own readers (issue 31): a file
// VTK opens is never refused, and both give the same grid, the same voxels and the same
// triangles. Skipped when ../shared/data is absent (its files are not the project's).
//
// Where they may differ, and why, is said per file: VTK 9.1's MetaImage reader drops
// TransformMatrix (Strata keeps it as the orientation, so only the grid and voxels are
// compared), and it inflates only the bytes CompressedDataSize claims (the frog understates
// its stream: Strata reads the whole stream, so the voxels past metaio's part are checked
// against 0, which is what VTK leaves there, and the rest bit for bit).

#include <gtest/gtest.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkImageReader2.h>
#include <vtkMetaImageReader.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSLCReader.h>
#include <vtkSmartPointer.h>
#include <vtkStructuredPoints.h>
#include <vtkStructuredPointsReader.h>
#include <vtkTriangleFilter.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLPolyDataReader.h>

#include <functional>

#include "io/volume_reader.h"
#include "io/vtk_mesh_reader.h"
#include "io_test_support.h"

namespace strata {
namespace {

struct VolumeFile {
    const char* path;  // under ../shared/data
    std::function<vtkSmartPointer<vtkImageData>(const std::string&)> readWithVtk;
    // Voxels from this flat index on are VTK's zeros, not the file's (see the frog).
    std::size_t vtkCompleteUpTo = SIZE_MAX;
};

template <class Reader>
vtkSmartPointer<vtkImageData> vtkImage(const std::string& path) {
    vtkNew<Reader> reader;
    reader->SetFileName(path.c_str());
    reader->Update();
    vtkSmartPointer<vtkImageData> image = vtkImageData::SafeDownCast(reader->GetOutput());
    return image;
}

const VolumeFile kVolumes[] = {
    {"anatomy/frog/frogtissue.mhd", vtkImage<vtkMetaImageReader>, 30963285},
    {"anatomy/headmr/HeadMRVolume.mhd", vtkImage<vtkMetaImageReader>},
    {"anatomy/vmtk_aorta/aorta.mha", vtkImage<vtkMetaImageReader>},
    {"anatomy/vmtk_aorta/aorta-final-levelset.mha", vtkImage<vtkMetaImageReader>},
    {"flow/carotid.vtk", vtkImage<vtkStructuredPointsReader>},
    {"protein/ironProt.vtk", vtkImage<vtkStructuredPointsReader>},
    {"molecule/hydrogen.vti", vtkImage<vtkXMLImageDataReader>},
    {"protein/neghip.slc", vtkImage<vtkSLCReader>},
};

class CorpusVolumes : public ::testing::TestWithParam<VolumeFile> {};

TEST_P(CorpusVolumes, ReadLikeVtksReader) {
    const VolumeFile& file = GetParam();
    const auto path = test::sharedFile(file.path);
    if (path.empty())
        GTEST_SKIP() << "shared data (" << file.path << ") not available";
    const auto volume = readVolume(path.string(), "");
    const vtkSmartPointer<vtkImageData> image = file.readWithVtk(path.string());
    ASSERT_TRUE(image);
    int dims[3];
    image->GetDimensions(dims);
    ASSERT_EQ(volume->dimensions, glm::ivec3(dims[0], dims[1], dims[2]));
    double spacing[3], origin[3];
    image->GetSpacing(spacing);
    image->GetOrigin(origin);
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(volume->spacing[a], spacing[a], 1e-9 * std::abs(spacing[a])) << a;
        EXPECT_NEAR(volume->origin[a], origin[a], 1e-9 * (1 + std::abs(origin[a]))) << a;
    }
    vtkDataArray* scalars = image->GetPointData()->GetScalars();
    ASSERT_TRUE(scalars);
    ASSERT_EQ(volume->components, scalars->GetNumberOfComponents());
    const std::size_t voxels = volume->voxelCount();
    ASSERT_EQ(std::size_t(scalars->GetNumberOfTuples()), voxels);
    std::size_t differ = 0, checkedZero = 0;
    for (std::size_t n = 0; n < voxels; ++n) {
        const int i = int(n % std::size_t(dims[0]));
        const int j = int(n / std::size_t(dims[0]) % std::size_t(dims[1]));
        const int k = int(n / (std::size_t(dims[0]) * std::size_t(dims[1])));
        for (int c = 0; c < volume->components; ++c) {
            const double vtk = scalars->GetComponent(vtkIdType(n), c);
            if (n >= file.vtkCompleteUpTo) {
                checkedZero += vtk == 0.0 ? 1 : 0;
                continue;
            }
            // Strata keeps 8- and 16-bit unsigned voxels and stores the rest as float32.
            const double strata = volume->value(i, j, k, c);
            differ += strata == double(float(vtk)) ? 0 : 1;
        }
    }
    EXPECT_EQ(differ, 0u) << file.path;
    if (file.vtkCompleteUpTo < voxels) {
        // VTK leaves zeros where metaio stopped; Strata has the file's labels there.
        EXPECT_EQ(checkedZero, voxels - file.vtkCompleteUpTo);
        std::size_t labelled = 0;
        for (std::size_t n = file.vtkCompleteUpTo; n < voxels; ++n)
            labelled += volume->bytes[n] != 0 ? 1 : 0;
        EXPECT_EQ(labelled, 2670u);
    }
}

INSTANTIATE_TEST_SUITE_P(SharedData, CorpusVolumes, ::testing::ValuesIn(kVolumes),
                         [](const auto& row) {
                             std::string name = row.param.path;
                             for (char& c : name)
                                 c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                             return name;
                         });

// The surfaces: the same points and the same triangles (VTK's polygons triangulated by its own
// filter, as Strata's reader triangulates them).
class CorpusMeshes : public ::testing::TestWithParam<const char*> {};

TEST_P(CorpusMeshes, ReadLikeVtksReader) {
    const auto path = test::sharedFile(GetParam());
    if (path.empty())
        GTEST_SKIP() << "shared data (" << GetParam() << ") not available";
    const auto mesh = readVtkMesh(path.string());
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName(path.string().c_str());
    vtkNew<vtkTriangleFilter> triangles;
    triangles->SetInputConnection(reader->GetOutputPort());
    triangles->PassVertsOff();
    triangles->PassLinesOff();
    triangles->Update();
    vtkPolyData* poly = triangles->GetOutput();
    ASSERT_EQ(mesh->positions.size(), std::size_t(poly->GetNumberOfPoints()));
    ASSERT_EQ(mesh->triangles.size(), std::size_t(poly->GetNumberOfCells()));
    for (vtkIdType p = 0; p < poly->GetNumberOfPoints(); ++p) {
        double x[3];
        poly->GetPoint(p, x);
        for (int a = 0; a < 3; ++a)
            ASSERT_EQ(mesh->positions[std::size_t(p)][a], float(x[a])) << "point " << p;
    }
    for (vtkIdType t = 0; t < poly->GetNumberOfCells(); ++t) {
        const vtkIdType* ids = nullptr;
        vtkIdType count = 0;
        poly->GetCellPoints(t, count, ids);
        ASSERT_EQ(count, 3);
        for (int v = 0; v < 3; ++v)
            ASSERT_EQ(vtkIdType(mesh->triangles[std::size_t(t)][v]), ids[v]) << "triangle " << t;
    }
}

INSTANTIATE_TEST_SUITE_P(SharedData, CorpusMeshes,
                         ::testing::Values("anatomy/atrium.vtp", "anatomy/carotid_artery_C0015.vtp",
                                           "anatomy/vmtk_aorta/aorta-surface.vtp"),
                         [](const auto& row) {
                             std::string name = row.param;
                             for (char& c : name)
                                 c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                             return name;
                         });

}  // namespace
}  // namespace strata
