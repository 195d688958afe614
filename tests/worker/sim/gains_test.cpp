// The names of the 12 tunable gains (worker/sim/gains.hpp): each is one slot of ControllerGains,
// in the order kq, kp, ki, c and axes 1..3; nothing else is a gain name.
#include "worker/sim/gains.hpp"

#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace dptune::sim {
namespace {

TEST(GainsTest, EveryNameIsItsOwnSlotInTheDocumentedOrder) {
  ControllerGains gains;
  Vec3* const vectors[] = {&gains.kq, &gains.kp, &gains.ki, &gains.c};
  std::set<const double*> slots;
  for (size_t k = 0; k < kGainNames.size(); ++k) {
    const std::string_view name = kGainNames[k];
    EXPECT_TRUE(IsGainName(name)) << name;
    double* slot = GainSlot(gains, name);
    ASSERT_NE(slot, nullptr) << name;
    EXPECT_EQ(slot, &(*vectors[k / 3])[static_cast<int>(k % 3)]) << name;
    slots.insert(slot);
  }
  EXPECT_EQ(slots.size(), kGainNames.size());
}

TEST(GainsTest, NothingElseIsAGainName) {
  ControllerGains gains;
  for (const char* name : {"", "k", "kq", "kq0", "kq4", "KQ1", "c12", "c0", "x1", "kd1", "kq1 "}) {
    EXPECT_FALSE(IsGainName(name)) << "'" << name << "'";
    EXPECT_EQ(GainSlot(gains, name), nullptr) << "'" << name << "'";
    EXPECT_EQ(GetGain(gains, name), std::nullopt) << "'" << name << "'";
  }
}

TEST(GainsTest, SetGainsSetsOnlyTheNamedAndGetGainReadsThem) {
  ControllerGains gains;
  const ControllerGains before = gains;
  const std::vector<std::string> names = {"kq2", "c3", "ki1"};
  const std::vector<double> values = {7.5, 0.125, 0.25};
  SetGains(gains, names, values);
  for (size_t i = 0; i < names.size(); ++i) EXPECT_EQ(GetGain(gains, names[i]), values[i]);
  EXPECT_EQ(gains.kq[0], before.kq[0]);
  EXPECT_EQ(gains.kp, before.kp);
  EXPECT_EQ(gains.c[0], before.c[0]);
}

TEST(GainsTest, TheOriginalControllerHasNoKq) {
  for (std::string_view name : kGainNames) {
    EXPECT_TRUE(GainAffects(ControllerKind::kModified, name)) << name;
    EXPECT_EQ(GainAffects(ControllerKind::kOriginal, name), name.substr(0, 2) != "kq") << name;
  }
}

}  // namespace
}  // namespace dptune::sim
