#include "protocols/enum_names.hpp"

namespace apparatus::protocols {

#define APPARATUS_ENUM_TABLE(Type, ...)                                   \
  template <>                                                            \
  EnumTable<Type> enumTable<Type>() {                                    \
    static const std::pair<const char*, Type> table[] = {__VA_ARGS__};   \
    return table;                                                        \
  }                                                                      \
  std::string toString(Type value) { return enumName(value); }

APPARATUS_ENUM_TABLE(MaterialModel, {"hazy-gloss", MaterialModel::HazyGloss},
                     {"haze-edit", MaterialModel::HazeEdit},
                     {"lambertian", MaterialModel::Lambertian},
                     {"scratched", MaterialModel::Scratched})
APPARATUS_ENUM_TABLE(ShapeKind, {"blob", ShapeKind::Blob}, {"sphere", ShapeKind::Sphere},
                     {"plate", ShapeKind::Plate}, {"mesh", ShapeKind::Mesh})
APPARATUS_ENUM_TABLE(LightingKind, {"envmap", LightingKind::Envmap},
                     {"procedural", LightingKind::Procedural})
APPARATUS_ENUM_TABLE(ProceduralPreset, {"studio", ProceduralPreset::Studio},
                     {"sky", ProceduralPreset::Sky}, {"uniform", ProceduralPreset::Uniform})
APPARATUS_ENUM_TABLE(CameraKind, {"orthographic", CameraKind::Orthographic},
                     {"perspective", CameraKind::Perspective})
APPARATUS_ENUM_TABLE(AnimationKind, {"none", AnimationKind::None}, {"rock", AnimationKind::Rock},
                     {"turntable", AnimationKind::Turntable})
APPARATUS_ENUM_TABLE(PixelFilter, {"box", PixelFilter::Box}, {"tent", PixelFilter::Tent})
APPARATUS_ENUM_TABLE(ProbeTableUse, {"auto", ProbeTableUse::Auto}, {"on", ProbeTableUse::On},
                     {"off", ProbeTableUse::Off})
APPARATUS_ENUM_TABLE(ToneMapKind, {"linear", ToneMapKind::Linear},
                     {"reinhard", ToneMapKind::Reinhard}, {"filmic", ToneMapKind::Filmic})
APPARATUS_ENUM_TABLE(ExposureMode, {"fixed", ExposureMode::Fixed},
                     {"set-percentile", ExposureMode::SetPercentile})
APPARATUS_ENUM_TABLE(ManipulationKind, {"flow-warp", ManipulationKind::FlowWarp},
                     {"halo-gain", ManipulationKind::HaloGain},
                     {"surface-flow", ManipulationKind::SurfaceFlow})
APPARATUS_ENUM_TABLE(WarpMask, {"none", WarpMask::None}, {"alpha", WarpMask::Alpha},
                     {"file", WarpMask::File})
APPARATUS_ENUM_TABLE(WarpEstimator, {"structure-tensor", WarpEstimator::StructureTensor},
                     {"mls", WarpEstimator::Mls})
APPARATUS_ENUM_TABLE(SurfaceFlowOperator, {"first-order", SurfaceFlowOperator::FirstOrder},
                     {"second-order", SurfaceFlowOperator::SecondOrder})
APPARATUS_ENUM_TABLE(SurfaceFlowPattern, {"noise", SurfaceFlowPattern::Noise},
                     {"file", SurfaceFlowPattern::File})
APPARATUS_ENUM_TABLE(ScratchProfileShape, {"v-groove", ScratchProfileShape::VGroove},
                     {"rounded", ScratchProfileShape::Rounded},
                     {"gaussian", ScratchProfileShape::Gaussian},
                     {"measured", ScratchProfileShape::Measured})
APPARATUS_ENUM_TABLE(ScratchBaseKind, {"ward", ScratchBaseKind::Ward},
                     {"hazy-gloss", ScratchBaseKind::HazyGloss},
                     {"lambertian", ScratchBaseKind::Lambertian})
APPARATUS_ENUM_TABLE(TaskKind, {"rating", TaskKind::Rating}, {"2afc", TaskKind::TwoAfc})
APPARATUS_ENUM_TABLE(PairingKind, {"reference", PairingKind::Reference},
                     {"all-pairs", PairingKind::AllPairs})
APPARATUS_ENUM_TABLE(SideBalance, {"counterbalanced", SideBalance::Counterbalanced},
                     {"random", SideBalance::Random})
APPARATUS_ENUM_TABLE(CorrectChoice, {"none", CorrectChoice::None}, {"lower", CorrectChoice::Lower},
                     {"higher", CorrectChoice::Higher})
APPARATUS_ENUM_TABLE(Presentation, {"side-by-side", Presentation::SideBySide},
                     {"sequential", Presentation::Sequential})
APPARATUS_ENUM_TABLE(OrderKind, {"fixed", OrderKind::Fixed}, {"shuffle", OrderKind::Shuffle},
                     {"latin-square", OrderKind::LatinSquare})
APPARATUS_ENUM_TABLE(BlockKind, {"none", BlockKind::None}, {"repetition", BlockKind::Repetition},
                     {"variable", BlockKind::Variable}, {"count", BlockKind::Count})
APPARATUS_ENUM_TABLE(PracticeSelection, {"random", PracticeSelection::Random},
                     {"first", PracticeSelection::First})


template <>
EnumTable<RangeSpacing> enumTable<RangeSpacing>() {
  static const std::pair<const char*, RangeSpacing> table[] = {{"linear", RangeSpacing::Linear},
                                                               {"log", RangeSpacing::Log}};
  return table;
}

#undef APPARATUS_ENUM_TABLE

}  // namespace apparatus::protocols
