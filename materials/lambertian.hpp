// Lambertian (ideal diffuse) reflection: f = albedo / pi, cosine-weighted sampling.
//
// Parameters: albedo in [0, 1] per channel (an albedo of 1 reflects all incident energy).
#pragma once

#include "materials/bsdf.hpp"

namespace apparatus::materials {

class Lambertian final : public Bsdf {
 public:
  explicit Lambertian(Rgb albedo) : m_albedo(albedo) {}

  Rgb eval(const Vec3& wo, const Vec3& wi) const override;
  double pdf(const Vec3& wo, const Vec3& wi) const override;
  std::optional<BsdfSample> sample(const Vec3& wo, double u1, double u2,
                                   double uLobe) const override;

  const Rgb& albedo() const { return m_albedo; }

 private:
  Rgb m_albedo;
};

// Cosine-weighted direction on the upper hemisphere (Malley's method), pdf cos(theta)/pi.
Vec3 sampleCosineHemisphere(double u1, double u2);

}  // namespace apparatus::materials
