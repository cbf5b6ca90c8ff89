#pragma once
/// @file contact_geometry.h
/// @brief Where a contact of a model meets the terrain, in the world frame: its gap phi,
/// the normal and tangent of the closest terrain feature, and the point of the robot that
/// touches (a sphere's surface point towards the terrain).
///
/// One definition for the transcription's guesses, the plan's contact fields, validation,
/// pictures and warm starts; the NLP blocks evaluate the same formulas on AD scalars
/// (transcription/cito_blocks.h).

#include <Eigen/Core>

#include "footfall/cito/models/contact_model.h"
#include "footfall/cito/terrain/terrain.h"

namespace footfall::cito {

/// @brief Contact c of a model at a configuration q, against a terrain.
struct ContactGeometry {
  double phi = 0.0;           ///< gap: distance of the contact's centre to the terrain minus its radius (m)
  Eigen::Vector2d centre;     ///< ContactPoint(q, c) (x, z)
  Eigen::Vector2d point;      ///< the robot's point closest to the terrain: centre - radius n
  Eigen::Vector2d normal;     ///< unit normal of the closest feature (away from the terrain)
  Eigen::Vector2d tangent;    ///< (n_z, -n_x): +x on flat ground
  int feature = Terrain::kGround;  ///< closest feature (Terrain::kGround or a box index)
};

inline ContactGeometry EvaluateContact(const ContactModel& model, const Terrain& terrain, const double* q, int c) {
  ContactGeometry g;
  double p[2];
  model.ContactPoint(q, c, p);
  g.centre = Eigen::Vector2d(p[0], p[1]);
  double nx, nz;
  g.phi = terrain.Distance(p[0], p[1], &nx, &nz, &g.feature) - model.contact_radius(c);
  g.normal = Eigen::Vector2d(nx, nz);
  g.tangent = Eigen::Vector2d(nz, -nx);
  g.point = g.centre - model.contact_radius(c) * g.normal;
  return g;
}

}  // namespace footfall::cito
