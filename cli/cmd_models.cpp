// homotex models NAME -o FILE [--size N] [--seed S]
#include "cli/commands.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/timer.h"
#include "models/patterns.h"
#include "models/teapot.h"
#include "models/volumes.h"

#include <cstdio>

namespace homotex::cli {

namespace {
struct ModelArgs {
    std::string name, out;
    int size = 0;
    std::uint64_t seed = models::default_seed;
};
const char* const volume_outputs = "volume models are written as .nii, .nii.gz, .nrrd, .mha, .dcm (one multi-frame DICOM file) or FOLDER/ (a DICOM series)";

// The volume formats `models` writes, by the output's name.
enum class VolumeOutput { none, nrrd, nifti, metaimage, dicom_file, dicom_series };

VolumeOutput volume_output(const std::string& out)
{
    if (ends_with_ci(out, ".nrrd")) return VolumeOutput::nrrd;
    if (ends_with_ci(out, ".nii") || ends_with_ci(out, ".nii.gz")) return VolumeOutput::nifti;
    if (ends_with_ci(out, ".mha")) return VolumeOutput::metaimage;
    if (ends_with_ci(out, ".dcm")) return VolumeOutput::dicom_file;
    if (!out.empty() && out.back() == '/') return VolumeOutput::dicom_series;
    return VolumeOutput::none;
}

void write_volume(const std::string& out, const Volume& v)
{
    DicomWriteOptions multiframe;
    multiframe.multiframe = true;
    switch (volume_output(out)) {
    case VolumeOutput::nrrd: return write_nrrd(out, v, true);
    case VolumeOutput::nifti: return write_nifti(out, v);
    case VolumeOutput::metaimage: return write_metaimage(out, v, true);
    case VolumeOutput::dicom_file: return write_dicom(out, v, multiframe);
    case VolumeOutput::dicom_series: return write_dicom(out, v);
    case VolumeOutput::none: break;
    }
    throw InputError(out, volume_outputs);
}

}   // namespace

void add_models(CLI::App& app)
{
    auto a = std::make_shared<ModelArgs>();
    CLI::App* sub = app.add_subcommand(
        "models", "Write a generated volume (ball torus genus2 dipole noise ct-head dose teapot-volume) or pattern (checker ramp skin waves)");
    sub->add_option("name", a->name, "ball, torus, genus2, dipole, noise, ct-head, dose, teapot-volume, checker, ramp, skin or waves")->required();
    sub->add_option("-o,--output", a->out,
                    "Output: .nii/.nii.gz/.nrrd/.mha/.dcm or FOLDER/ (a DICOM series) for volumes, an image (.png, .tif, .exr) for patterns")
        ->required();
    sub->add_option(
        "--size", a->size,
        "Samples per axis (volumes; default 101, noise 64, ct-head 160, dose 100 along x, teapot-volume 128 along its longest side) or pixels per side (patterns; default 512)");
    sub->add_option("--seed", a->seed, "Seed for noise and skin")->capture_default_str();
    sub->callback([a] {
        if (a->name == "teapot-volume") {
            const int n = a->size ? a->size : models::default_teapot_volume_size;
            if (n < 16 || n > 1024) throw InputError("--size", "teapot-volume takes 16 to 1024 samples along its longest side, got " + std::to_string(n));
            if (volume_output(a->out) == VolumeOutput::none) throw InputError(a->out, volume_outputs);
            check_output_folder(a->out);
            const Stopwatch clock;
            models::DistanceVolumeStats st;
            const Volume v = models::patch_distance_volume(models::utah_teapot(), n, &st);
            write_volume(a->out, v);
            std::printf("%s: the Utah teapot (models/teapot.bpt) as signed distance, positive inside; %dx%dx%d samples at %.5g (the patches' units); iso 0\n",
                        a->out.c_str(), v.nx, v.ny, v.nz, st.spacing);
            std::printf(
                "distance and winding number on %zu triangles (chordal error %.3g); %ld samples inside, %ld with winding number in 0.25 .. 0.75; %.2f s\n",
                st.triangles, st.chordal_error, st.inside, st.ambiguous, clock.seconds());
            return;
        }
        models::VolumeModel vm;
        const bool is_volume = a->name == "ball" || a->name == "torus" || a->name == "genus2" || a->name == "dipole" || a->name == "noise" ||
            a->name == "ct-head" || a->name == "dose";
        if (is_volume) {
            const int n = a->size ? a->size : models::default_size(a->name);
            if (n < 8 || n > 1024) throw InputError("--size", "volumes take 8 to 1024 samples per axis, got " + std::to_string(n));
            models::make_volume_model(a->name, n, a->seed, vm);
            write_volume(a->out, vm.volume);
            const Volume& v = vm.volume;
            std::printf("%s: %s; %d x %d x %d samples at %g mm; iso %g\n", a->out.c_str(), vm.description.c_str(), v.nx, v.ny, v.nz, v.spacing.x(), vm.iso);
            return;
        }
        const int n = a->size ? a->size : models::default_pattern_size;
        if (n < 4 || n > 16384) throw InputError("--size", "patterns take 4 to 16384 pixels per side, got " + std::to_string(n));
        Image img;
        PixelDepth depth = PixelDepth::u8;
        if (a->name == "checker")
            img = models::checker(n);
        else if (a->name == "ramp")
            img = models::ramp(n), depth = PixelDepth::u16;
        else if (a->name == "skin")
            img = models::skin(n, a->seed);
        else if (a->name == "waves")
            img = models::waves(n);
        else
            throw InputError(a->name, "unknown model (use ball, torus, genus2, dipole, noise, ct-head, dose, teapot-volume, checker, ramp, skin or waves)");
        if (ends_with_ci(a->out, ".exr")) depth = PixelDepth::f32;
        write_image(a->out, img, depth);
        std::printf("%s: %s pattern, %dx%d\n", a->out.c_str(), a->name.c_str(), n, n);
    });
}

}   // namespace homotex::cli
