// Candidate risk: decision rules that let the sampling planner (sampling_planner.h) use an
// imperfect collision model. The planner scores a few hundred candidate action sequences
// and would otherwise drive the cheapest, which is where a learnt model's misjudgements
// concentrate: among many candidates some colliding ones get a low p by chance, and the
// argmin finds them (the optimiser's curse; in Table III every learnt BADGR model drove
// into obstacles this way while its in-loop AUC was 0.79-0.94).
//
//   - NeighbourhoodRisk (ours): a candidate's risk is the largest p among itself and its
//     k nearest candidates in action space, so a low p that its neighbours contradict
//     does not count as safe. With a perfect model nothing changes where no neighbour
//     collides.
//   - MppiMean (BADGR's): the exp(-(J - J_min) / temperature) weighted average of the
//     candidates, the sequence BADGR executes (its MPPI mean), which averages a single
//     misjudged candidate away instead of picking it.
//
// Thread-safety: pure functions.
#ifndef FEDEC_ROBOT_NAV_CANDIDATE_RISK_H_
#define FEDEC_ROBOT_NAV_CANDIDATE_RISK_H_

#include <span>
#include <vector>

#include "robot/nav/control_sequence.h"

namespace fedec::robot::nav {

// The squared distance between two sequences of equal length, each control scaled by the
// limits (v / v_max, omega / omega_max), summed over the steps. REQUIRES: equal sizes.
double ActionDistanceSquared(const ControlSequence& a, const ControlSequence& b,
                             const ControlLimits& limits);

// risk[i] = max of p[i] and p[j] over the `neighbours` candidates j != i nearest to i by
// ActionDistanceSquared (all of them if there are fewer). neighbours = 0 returns p.
// REQUIRES: p.size() == candidates.size(), neighbours >= 0.
std::vector<double> NeighbourhoodRisk(std::span<const ControlSequence> candidates,
                                      std::span<const double> p, const ControlLimits& limits,
                                      int neighbours);

// The exp(-(cost[i] - min cost) / temperature) weighted average of the candidates, step by
// step; `weights` (if not null) gets the normalised weights. REQUIRES: candidates not
// empty, all of one length, cost.size() == candidates.size(), temperature > 0.
ControlSequence MppiMean(std::span<const ControlSequence> candidates, std::span<const double> cost,
                         double temperature, std::vector<double>* weights = nullptr);

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_CANDIDATE_RISK_H_
