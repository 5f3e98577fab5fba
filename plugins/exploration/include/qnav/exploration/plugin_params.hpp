#pragma once
// Parameters shared by the exploration node generators, declared once so every plugin spells
// and documents them alike, and their translation into the library's options (with the
// paper's settings from base.yaml: body radius, camera FOV, map range, Eq. 3 / Eq. 4 weights).
#include "qnav/config/params.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/exploration/cylinder_sampling.hpp"
#include "qnav/exploration/frontier.hpp"
#include "qnav/exploration/safe_path_field.hpp"
#include "qnav/exploration/viewpoint_scoring.hpp"
#include "qnav/exploration/visibility.hpp"
#include "qnav/plugin/plugin.hpp"

namespace qnav::exploration {

// floor_z, min_height, max_height: the flying band of viewpoints.
ParamList band_params();
// min_cluster_size, cluster_tolerance, max_cluster_extent, cluster_sample, frontier_margin.
ParamList clustering_params();
// safety_margin, unknown_space, unknown_cost, path_cell, max_path_length, path_extent.
ParamList path_params();

ClusteringOptions clustering_options(const Params& p);
// radius_min, radius_max, height_span with the spacing of base.yaml's viewpoints section;
// checks radius_min <= radius_max.
CylinderSampling cylinder_options(const Params& p, const Settings& s);
// Checks the band (min_height < max_height) and names the key path when it is wrong.
SafePathOptions path_options(const Params& p, const PluginContext& ctx);
Frustum camera_frustum(const Settings& s);
ViewpointWeights viewpoint_weights(const Settings& s);

}  // namespace qnav::exploration
