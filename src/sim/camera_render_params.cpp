// Loading and saving the renderer's parameters (config/sim/camera_render.yaml).

#include <sstream>
#include <string>
#include <vector>

#include "io/yaml_params.hpp"
#include "rovar/error.hpp"
#include "rovar/sim/camera_render.hpp"

namespace rovar::sim {
namespace {

// Every parameter, in file order (load, save and == go through this table).
const std::vector<io::ParamField<RenderParams>>& Fields() {
  using P = RenderParams;
  static const std::vector<io::ParamField<P>> fields = {
      io::RealField("light_gamma", &P::light_gamma, "irradiance = lighting^light_gamma"),
      io::RealField("electrons_per_ms", &P::electrons_per_ms,
                    "photo-electrons per ms from white at irradiance 1"),
      io::RealField("full_well_e", &P::full_well_e, "electrons at 255 DN, gain 1"),
      io::RealField("read_noise_e", &P::read_noise_e, "read noise, electrons rms"),
      io::RealField("target_mean_dn", &P::target_mean_dn, "auto exposure target, mean DN"),
      io::RealField("min_exposure_ms", &P::min_exposure_ms, "shortest exposure, ms"),
      io::RealField("max_exposure_ms", &P::max_exposure_ms, "longest exposure, ms"),
      io::RealField("max_gain", &P::max_gain, "highest analogue gain"),
      io::RealField("optics_sigma_px", &P::optics_sigma_px, "lens blur, Gaussian sigma, px"),
      io::RealField("texel_m", &P::texel_m, "texture texel size, m"),
      io::IntegerField("tile_texels", &P::tile_texels,
                       "texels per texture tile side, a power of two"),
      io::RealField("detail_gain", &P::detail_gain, "contrast of the texture detail layer"),
      io::IntegerField("max_blur_samples", &P::max_blur_samples,
                       "most samples along a motion-blur streak"),
  };
  return fields;
}

}  // namespace

bool RenderParams::operator==(const RenderParams& other) const {
  return io::SameParamFields(*this, other, Fields());
}

RenderParams LoadRenderParams(const std::string& path) {
  const YAML::Node root = io::LoadYamlMap(path, "camera render parameters");
  RenderParams params;
  io::ReadParamFields(path, root, Fields(), &params);
  std::string error;
  if (!params.IsValid(&error)) throw DataError(path, 0, 0, "", error);
  return params;
}

void SaveRenderParams(const RenderParams& params, const std::string& path) {
  std::ostringstream out;
  out << "# Camera render parameters (rovar::sim::RenderParams, "
         "include/rovar/sim/camera_render.hpp).\n";
  io::WriteParamFields(params, Fields(), out);
  io::WriteTextFile(path, out.str());
}

}  // namespace rovar::sim
