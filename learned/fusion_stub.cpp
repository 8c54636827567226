// FusionNet in a build without libtorch (-DROVAR_WITH_TORCH=OFF): every entry point says
// that the learned fusion is not built in (rovar/learned/fusion_model.hpp).
#include "rovar/error.hpp"
#include "rovar/learned/fusion_model.hpp"
#include "rovar/learned/runtime.hpp"

namespace rovar::learned {
namespace {

[[noreturn]] void NotBuiltIn() { throw DataError(NotBuiltInMessage("FusionNet")); }

}  // namespace

struct FusionModel::Impl {};

FusionModel::FusionModel() { NotBuiltIn(); }
FusionModel::FusionModel(const FusionNetConfig&, uint64_t) { NotBuiltIn(); }
FusionModel::~FusionModel() = default;
FusionModel::FusionModel(FusionModel&&) noexcept = default;
FusionModel& FusionModel::operator=(FusionModel&&) noexcept = default;
FusionModel FusionModel::Load(const std::string&) { NotBuiltIn(); }
void FusionModel::Save(const std::string&) const { NotBuiltIn(); }
void FusionModel::Reset() { NotBuiltIn(); }
FusionOutput FusionModel::Step(const NodeFeatures&) { NotBuiltIn(); }
std::vector<FusionOutput> FusionModel::Run(const Sequence&) const { NotBuiltIn(); }
const FusionNetConfig& FusionModel::config() const { NotBuiltIn(); }
const Normalization& FusionModel::normalization() const { NotBuiltIn(); }
void FusionModel::set_normalization(const Normalization&) { NotBuiltIn(); }
int64_t FusionModel::parameter_count() const { NotBuiltIn(); }
double FusionModel::covariance_scale() const { NotBuiltIn(); }
void FusionModel::set_covariance_scale(double) { NotBuiltIn(); }
Eigen::Vector2d FusionModel::attention_mean() const { NotBuiltIn(); }
void FusionModel::set_attention_mean(const Eigen::Vector2d&) { NotBuiltIn(); }

FusionModel TrainFusion(const std::vector<Sequence>&,
                        const std::vector<Sequence>&,
                        const FusionNetConfig&,
                        const TrainOptions&,
                        TrainReport*,
                        const std::function<void(const TrainEpoch&)>&) {
  NotBuiltIn();
}

}  // namespace rovar::learned
