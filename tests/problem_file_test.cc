// Problem files that must be refused when they are parsed, with the field named (issue 13, "No
// request kills a planner" and "Errors that name the field"): each case mutates an example and
// expects ParseProblem's ProblemError to name `field` and say `says`.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "footfall/cito/transcription/problem_file.h"

using namespace footfall::cito;

namespace {

std::string ExampleText(const std::string& name) {
  std::ifstream in(std::string(FOOTFALL_EXAMPLES) + "/" + name);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// `text` with the first `from` replaced by `to` (the test fails if `from` is absent).
std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the example";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

struct BadFile {
  const char* name;
  const char* example;
  const char* from;
  const char* to;
  const char* field;
  const char* says;
};

const BadFile kBadFiles[] = {
    {"negative_thigh_mass", "hopper_hop_towr.yaml", "model: planar_hopper\n",
     "model: planar_hopper\nparameters: {thigh_mass: -1}\n", "parameters.thigh_mass", "must be positive, got -1"},
    {"negative_inertia", "hopper_hop_towr.yaml", "model: planar_hopper\n",
     "model: planar_hopper\nparameters: {body_inertia: -0.4}\n", "parameters.body_inertia", "must be positive"},
    {"zero_foot_inertia", "hopper_hop_towr.yaml", "model: planar_hopper\n",
     "model: planar_hopper\nparameters: {foot_inertia: 0}\n", "parameters.foot_inertia", "must be positive"},
    {"zero_torque_limit", "hopper_hop_towr.yaml", "model: planar_hopper\n",
     "model: planar_hopper\nparameters: {hip_torque_max: 0}\n", "parameters.hip_torque_max", "must be positive"},
    {"pitch_min_over_max", "hopper_hop_towr.yaml", "model: planar_hopper\n",
     "model: planar_hopper\nparameters: {pitch_min: 1, pitch_max: -1}\n", "parameters.pitch_min",
     "need pitch_min < pitch_max, got 1 and -1"},
    {"leg_min_over_max", "hopper_hop_towr.yaml", "model: planar_hopper\n",
     "model: planar_hopper\nparameters: {leg_min: 0.8}\n", "parameters.leg_min", "need leg_min < leg_max"},
    {"negative_gravity", "ball_throw.yaml", "{mass: 1.0, radius: 0.1}", "{mass: 1.0, radius: 0.1, gravity: -9.81}",
     "parameters.gravity", "must be >= 0"},
    {"negative_ball_mass", "ball_throw.yaml", "mass: 1.0", "mass: -2", "parameters.mass", "must be positive"},
    {"start_below_ground", "hopper_hop_towr.yaml", "q: [0.0, 0.55, 0.0, 0.0, 0.55]", "q: [0.0, -0.5, 0.0, 0.0, 0.55]",
     "initial.q", "inside the terrain"},
    {"ball_start_below_ground", "ball_throw.yaml", "q: [0.0, 1.0]", "q: [0.0, 0.05]", "initial.q",
     "inside the terrain"},
    {"start_outside_pitch_limits", "hopper_hop_towr.yaml", "q: [0.0, 0.55, 0.0, 0.0, 0.55]",
     "q: [0.0, 0.55, 1.5, 0.0, 0.55]", "initial.q[2] (pitch)", "outside the model's limits [-1, 1]"},
    {"start_leg_outside_limits", "hopper_hop_towr.yaml", "q: [0.0, 0.55, 0.0, 0.0, 0.55]",
     "q: [0.0, 1.55, 0.0, 0.0, -1.0]", "initial.q[4] (leg)", "outside the model's limits"},
    {"goal_inside_platform", "hopper_block_towr.yaml", "q: [1.0, null, 0.0, 0.0, 0.55]",
     "q: [1.0, 0.3, 0.0, 0.0, 0.55]", "final.q", "inside the terrain"},
    {"goal_outside_limits", "hopper_hop_towr.yaml", "q: [1.0, null, 0.0, 0.0, 0.55]", "q: [1.0, null, 0.0, 2.0, 0.55]",
     "final.q[3] (hip)", "outside the model's limits"},
    {"huge_number", "ball_throw.yaml", "launch: 1.0", "launch: 1e308", "costs.launch", "must be within +-1e+06"},
    {"huge_dt", "ball_throw.yaml", "dt: 0.04", "dt: 1e300", "horizon.dt", "must be within +-1e+06"},
    {"missing_steps", "ball_throw.yaml", "{steps: 30, dt: 0.04,", "{dt: 0.04,", "horizon.steps",
     "missing required field"},
    {"missing_dt", "ball_throw.yaml", "{steps: 30, dt: 0.04,", "{steps: 30,", "horizon.dt", "missing required field"},
    {"missing_initial_q", "ball_throw.yaml", "  q: [0.0, 1.0]\n", "", "initial.q", "missing required field"},
    {"duplicate_top_level_key", "ball_throw.yaml", "friction: {mu: 0.5, model: cone}",
     "friction: {mu: 0.5, model: cone}\nfriction: {mu: 0.9}", "friction", "duplicate key"},
    {"duplicate_inner_key", "ball_throw.yaml", "{steps: 30, dt: 0.04,", "{steps: 30, dt: 0.04, steps: 3,",
     "horizon.steps", "duplicate key"},
    {"standing_of_two_contacts", "hopper_block_towr.yaml", "  standing: [true]\n", "  standing: [true, true]\n",
     "final.standing", "expected one true or false per contact (1)"},
    {"standing_not_a_boolean", "hopper_block_towr.yaml", "  standing: [true]\n", "  standing: [maybe]\n",
     "final.standing[0]", "expected true or false"},
    {"hold_longer_than_the_horizon", "hopper_block_towr.yaml", "  hold: 0.1\n", "  hold: 2.5\n", "final.hold",
     "must be in [0, steps * dt] s, got 2.5"},
    {"hold_without_a_final_velocity", "hopper_block_towr.yaml", "  v: [0, 0, 0, 0, 0]\n  standing:", "  standing:",
     "final.hold", "needs final.v"},
    {"negative_swing_clearance", "hopper_hop_towr.yaml", "swing_clearance: 0.03}", "swing_clearance: -0.01}",
     "contact.swing_clearance", "must be in [0, 0.5] m"},
    {"standing_pose_that_cannot_stand", "biped_walk.yaml", "q: [1.0, null, 0.0, -0.5368078184",
     "q: [1.0, null, 0.0, -0.537", "final.q", "this pose needs the base at z ="},
    {"flight_guess_of_a_ball", "ball_throw.yaml", "solver: {", "solver: {initial_guess: flight, ",
     "solver.initial_guess", "flight needs a floating base (x, z) with actuators"},
    {"flight_time_without_flight", "hopper_block_towr.yaml", "solver: {", "solver: {flight_time: 0.3, ",
     "solver.flight_time", "only with initial_guess: flight"},
    {"phases_that_do_not_fill_the_horizon", "hopper_hop_phases.yaml", "[[0.8, 0.4, 0.8]]", "[[0.8, 0.4, 0.7]]",
     "contact.phases[0]", "the phases add up to 1.9"},
    {"negative_phase", "hopper_hop_phases.yaml", "[[0.8, 0.4, 0.8]]", "[[0.8, -0.4, 1.6]]", "contact.phases[0]",
     "a phase duration must be >= 0"},
    {"nan_phase", "hopper_hop_phases.yaml", "[[0.8, 0.4, 0.8]]", "[[0.8, .nan, 0.8]]", "contact.phases[0][1]", "finite"},
    {"phases_of_two_contacts_for_one", "hopper_hop_phases.yaml", "[[0.8, 0.4, 0.8]]", "[[0.8, 1.2], [2.0]]",
     "contact.phases", "one list of phase durations per contact (1)"},
    {"phases_ending_in_flight_with_final_standing", "hopper_hop_phases.yaml", "[[0.8, 0.4, 0.8]]", "[[0.8, 1.2]]",
     "contact.phases[0]", "its last phase is a swing"},
    {"footholds_without_a_gait", "hopper_hop_towr.yaml", "solver: {", "solver: {initial_guess: footholds, ",
     "solver.initial_guess", "footholds needs a gait: contact.phases"},
    {"footholds_of_a_ball", "ball_throw.yaml", "solver: {", "solver: {initial_guess: footholds, ", "solver.initial_guess",
     "footholds needs a floating base (x, z, pitch) and joints"},
    {"flight_longer_than_the_horizon", "hopper_block_towr.yaml", "solver: {",
     "solver: {initial_guess: flight, flight_time: 2.0, ", "solver.flight_time", "must be in [dt, (steps - 2) dt]"},
};

class BadProblemFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadProblemFile, IsRefusedNamingTheField) {
  const BadFile& c = GetParam();
  const std::string yaml = Replaced(ExampleText(c.example), c.from, c.to);
  try {
    ParseProblem(yaml, c.name);
    FAIL() << "accepted:\n" << yaml;
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_NE(e.message().find(c.says), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, BadProblemFile, ::testing::ValuesIn(kBadFiles),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(ProblemFile, EveryExampleStillParses) {
  for (const char* name : {"ball_throw.yaml", "hopper_hop_towr.yaml", "hopper_block_towr.yaml", "biped_walk.yaml"})
    EXPECT_NO_THROW(ParseProblem(ExampleText(name), name)) << name;
}

TEST(ProblemFile, TenMegabyteModelNameIsCutInTheMessage) {
  const std::string name(10 << 20, 'm');
  try {
    ParseProblem("model: " + name + "\nhorizon: {steps: 3, dt: 0.1}\ninitial: {q: [0, 1]}\n", "big");
    FAIL();
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), "model");
    EXPECT_LT(std::string(e.what()).size(), 300u);
    EXPECT_NE(e.message().find("(10485760 bytes)"), std::string::npos) << e.message();
  }
}

}  // namespace

// The gateway's derived variants: a gait set on a contact-implicit problem, or dropped from a
// phase-based one, changes only the schedule.
TEST(ContactPhases, SetAndDroppedInTheTextChangeOnlyTheSchedule) {
  const std::string towr = ExampleText("hopper_hop_towr.yaml"), phased = ExampleText("hopper_hop_phases.yaml");
  EXPECT_FALSE(HasContactPhases(towr));
  EXPECT_TRUE(HasContactPhases(phased));
  EXPECT_FALSE(HasContactPhases("model: [unclosed"));
  const ProblemDefinition a = ParseProblem(WithContactPhases(towr, {{0.8, 0.4, 0.8}}));
  const ProblemDefinition b = ParseProblem(phased);
  EXPECT_EQ(a.spec.contact_schedule, b.spec.contact_schedule);
  const ProblemDefinition c = ParseProblem(WithContactPhases(phased, {}));
  EXPECT_TRUE(c.spec.contact_schedule.empty());
  EXPECT_EQ(c.spec.initial_guess, InitialGuessShape::kStraightLine) << "footholds needs the gait dropped";
  const ProblemDefinition d = ParseProblem(towr);
  for (const ProblemDefinition* p : {&a, &c}) {
    EXPECT_EQ(p->spec.steps, d.spec.steps);
    EXPECT_EQ(p->spec.dt, d.spec.dt);
    EXPECT_EQ(p->spec.no_slip, d.spec.no_slip);
    EXPECT_EQ(p->spec.swing_clearance, d.spec.swing_clearance);
    EXPECT_EQ(p->spec.max_touchdown_speed, d.spec.max_touchdown_speed);
    EXPECT_EQ(p->spec.final_standing, d.spec.final_standing);
    for (int i = 0; i < d.spec.q_final.size(); ++i)
      EXPECT_TRUE(p->spec.q_final[i] == d.spec.q_final[i] || (std::isnan(p->spec.q_final[i]) && std::isnan(d.spec.q_final[i])))
          << "final.q[" << i << "]";
    EXPECT_EQ(p->spec.final_hold, d.spec.final_hold);
  }
  EXPECT_THROW(WithContactPhases("- a list", {{1.0}}), ProblemError);
}
