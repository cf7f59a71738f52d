// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Rectification (the paper's section III-B; SPEC §4), the middle box of
// Fig. 3, in rectification/:
//   params.hpp           RectificationParams
//   feature_memory.hpp   an object's model memory; individuation by feature of a voxel set
//   individual.hpp       an individual of a frame, GraphDecision, the memory of true objects
//   split_by_feature.hpp a segment split among the objects it holds; new candidates, leftovers
//   fragments.hpp        clusters too small to be segments, folded into the graph
//   rectifier.hpp        Rectifier: the graph's classification carried out (the proposed method)
//   feature_only.hpp     FeatureOnly: the individuation-by-feature baseline
#pragma once

#include "finst/rectification/feature_only.hpp"
#include "finst/rectification/rectifier.hpp"
