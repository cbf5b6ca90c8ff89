#pragma once
// Every complementarity strategy x NLP backend, for parameterized MPCC tests.
#include <gtest/gtest.h>

#include <string>

#include "footfall/cito/mpcc/complementarity.h"

namespace footfall::cito::testing_cases {

struct StrategyCase {
  ComplementarityMethod method;
  std::string solver;
};

inline auto AllStrategyCases() {
  return ::testing::Values(StrategyCase{ComplementarityMethod::kRelaxation, "ipopt"},
                           StrategyCase{ComplementarityMethod::kFischerBurmeister, "ipopt"},
                           StrategyCase{ComplementarityMethod::kAugmentedLagrangian, "ipopt"},
                           StrategyCase{ComplementarityMethod::kRelaxation, "nlopt"},
                           StrategyCase{ComplementarityMethod::kFischerBurmeister, "nlopt"},
                           StrategyCase{ComplementarityMethod::kAugmentedLagrangian, "nlopt"});
}

inline std::string StrategyCaseName(const ::testing::TestParamInfo<StrategyCase>& info) {
  return ToString(info.param.method) + "_" + info.param.solver;
}

}  // namespace footfall::cito::testing_cases
