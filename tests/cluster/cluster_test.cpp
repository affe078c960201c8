// The studies split over ranks (cluster/cluster.hpp), with ranks as threads of this process:
// the merged result equals the one-process run bit for bit (every field the CLI prints but the
// wall times), whatever the number of ranks; the messages survive their round trip; a failure
// on one rank reaches every rank instead of leaving them waiting.

#include "armctl/cluster/cluster.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>

#include "armctl/cluster/archive.hpp"
#include "armctl/report/json_export.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/roa.hpp"
#include "armctl/study/robustness.hpp"
#include "armctl/study/sweep.hpp"
#include "support/test_support.hpp"
#include "support/thread_cluster.hpp"

namespace armctl {
namespace {

using testing::RunRanks;
using testing::WithoutTimings;

// A linear and a fuzzy controller, an observer pair, an arm of uncertain mass and damping.
scenario::Scenario ClusterScenario() {
  return scenario::LoadScenarioFile(testing::SourceDir() + "/tests/data/scenarios/cluster.toml");
}

nlohmann::json DesignsJson(const study::DesignSet& d) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : d.controllers) out.push_back(report::ToJson(c));
  for (const auto& o : d.observers) out.push_back(report::ToJson(o));
  return WithoutTimings(out);
}

TEST(ClusterTest, JobsOfSplitsEveryIndexOnceAndInOrder) {
  for (const size_t count : {0, 1, 7, 100}) {
    for (const int ranks : {1, 2, 3, 8}) {
      std::multiset<size_t> all;
      for (int r = 0; r < ranks; ++r) {
        const std::vector<size_t> jobs = cluster::JobsOf(count, r, ranks);
        EXPECT_TRUE(std::is_sorted(jobs.begin(), jobs.end()));
        // Shares differ by at most one job.
        EXPECT_LE(jobs.size(), count / static_cast<size_t>(ranks) + 1);
        EXPECT_GE(jobs.size(), count / static_cast<size_t>(ranks));
        all.insert(jobs.begin(), jobs.end());
      }
      ASSERT_EQ(all.size(), count);
      size_t expected = 0;
      for (const size_t i : all) EXPECT_EQ(i, expected++);
    }
  }
}

TEST(ClusterTest, ArchiveRoundTripIsExactAndRefusesBrokenMessages) {
  const std::vector<double> v = {0.1, -0.0, 1e-310, 5e300};
  const std::optional<std::string> name = "lqr1";
  Eigen::MatrixXd M = Eigen::MatrixXd::Random(3, 5);
  Eigen::VectorXcd z(2);
  z << std::complex<double>(1.0, -2.0), std::complex<double>(0.5, 3.25);
  const std::variant<int, std::string> alt = std::string("b");
  const std::string bytes = cluster::Pack(v, name, M, z, alt);

  std::vector<double> v2;
  std::optional<std::string> name2;
  Eigen::MatrixXd M2;
  Eigen::VectorXcd z2;
  std::variant<int, std::string> alt2;
  cluster::Unpack(bytes, v2, name2, M2, z2, alt2);
  EXPECT_EQ(v2, v);
  EXPECT_EQ(std::signbit(v2[1]), true);
  EXPECT_EQ(name2, name);
  EXPECT_EQ(M2, M);
  EXPECT_EQ(z2, z);
  EXPECT_EQ(alt2, alt);

  // Cut short anywhere, or one byte too many: refused, never read past the end.
  for (size_t n = 0; n < bytes.size(); ++n) {
    EXPECT_THROW(cluster::Unpack(bytes.substr(0, n), v2, name2, M2, z2, alt2),
                 cluster::MessageError)
        << "cut at " << n;
  }
  EXPECT_THROW(cluster::Unpack(bytes + "x", v2, name2, M2, z2, alt2), cluster::MessageError);
  // A count larger than the message: refused before any allocation.
  std::string huge(8, '\xff');
  EXPECT_THROW(cluster::Unpack(huge, v2), cluster::MessageError);
  // A fixed-size matrix of another shape.
  Eigen::Matrix4d fixed;
  EXPECT_THROW(cluster::Unpack(cluster::Pack(Eigen::MatrixXd(Eigen::MatrixXd::Zero(3, 4))), fixed),
               cluster::MessageError);
}

TEST(ClusterTest, AFailureOnOneRankReachesEveryRank) {
  std::atomic<int> peer_failed{0}, own_failure{0};
  RunRanks(3, [&](const cluster::Cluster& c) {
    try {
      cluster::Phase(c, [&] {
        if (c.rank() == 1) throw std::invalid_argument("rank one's input");
      });
    } catch (const cluster::PeerFailed& e) {
      EXPECT_EQ(e.rank(), 1);
      EXPECT_TRUE(e.bad_input());
      EXPECT_STREQ(e.what(), "rank one's input");
      ++peer_failed;
    } catch (const std::invalid_argument&) {
      EXPECT_EQ(c.rank(), 1);
      ++own_failure;
    }
  });
  EXPECT_EQ(peer_failed, 2);
  EXPECT_EQ(own_failure, 1);
}

TEST(ClusterTest, DesignsMadeOnceEachEqualTheOneProcessDesigns) {
  const scenario::Scenario s = ClusterScenario();
  const nlohmann::json reference = DesignsJson(study::DesignAll(s));
  for (const int ranks : {2, 3, 5}) {  // 5 ranks for 4 designs: one rank designs nothing
    RunRanks(ranks, [&](const cluster::Cluster& c) {
      const study::DesignSet d = study::DesignAll(s, c);
      // Every rank holds every design, each a copy of what one rank made.
      EXPECT_EQ(DesignsJson(d), reference) << "rank " << c.rank() << " of " << ranks;
      const study::FuzzyDesignOn* f = d.FindController("pdc")->pdc();
      ASSERT_NE(f, nullptr);
      EXPECT_EQ(f->ts_model->rules(), 16);
    });
  }
}

// Every kind of design the project's scenarios make (discrete ones, observers in both forms,
// the thesis's 32-rule models) crosses ranks whole: a field the messages forgot differs here.
TEST(ClusterTest, EveryScenarioDesignCrossesRanksWhole) {
  for (const char* name : {"thesis.toml", "digital.toml", "regions.toml"}) {
    const scenario::Scenario s =
        scenario::LoadScenarioFile(testing::SourceDir() + "/scenarios/" + name);
    const nlohmann::json reference = DesignsJson(study::DesignAll(s));
    RunRanks(2, [&](const cluster::Cluster& c) {
      EXPECT_EQ(DesignsJson(study::DesignAll(s, c)), reference) << name << ", rank " << c.rank();
    });
  }
}

TEST(ClusterTest, RobustnessOverRanksEqualsTheOneProcessStudy) {
  const scenario::Scenario s = ClusterScenario();
  study::RobustnessOptions o;
  o.threads = 2;
  o.worst_case_runs = 12;
  // The PDC's robust certificate alone takes seconds: the linear loops' are made here.
  o.only = {"pp_run", "lqr_obs"};
  const study::DesignSet designs = study::DesignAll(s);
  const study::RobustnessStudy one = study::AnalyseRobustness(s, designs, o);
  const std::string csv = study::RobustnessCsv(one);
  const nlohmann::json json = WithoutTimings(report::ToJson(one));
  // A certificate found (sent whole from the rank that made it), a search made.
  ASSERT_TRUE(one.entries[0].certificate && one.entries[0].certificate->found);
  ASSERT_TRUE(one.entries[1].worst_case.has_value());
  for (const int ranks : {2, 3}) {
    RunRanks(ranks, [&](const cluster::Cluster& c) {
      study::RobustnessOptions mine = o;
      mine.threads = 1;
      const study::DesignSet d = study::DesignAll(s, c);
      const study::RobustnessStudy split = study::AnalyseRobustness(s, d, mine, c);
      if (!c.root()) return;
      EXPECT_EQ(study::RobustnessCsv(split), csv) << ranks << " ranks";
      EXPECT_EQ(WithoutTimings(report::ToJson(split)), json) << ranks << " ranks";
    });
  }
}

TEST(ClusterTest, RegionsOverRanksEqualTheOneProcessAnalysis) {
  const scenario::Scenario s = ClusterScenario();
  study::RoaOptions o;
  o.samples = 40;
  o.grid = 4;
  o.t_end = 1.5;
  o.threads = 2;
  study::DesignSet designs;
  const std::vector<study::RoaEntry> one = study::AnalyseRegions(s, o, &designs);
  const auto json = [&](const std::vector<study::RoaEntry>& entries) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& e : entries) out[e.name] = report::ToJson(e, o);
    return WithoutTimings(out);
  };
  const nlohmann::json reference = json(one);
  const std::string csv = study::RoaCsv(one);
  ASSERT_EQ(one.size(), 4u);  // three controllers and the pair
  for (const int ranks : {2, 3}) {
    RunRanks(ranks, [&](const cluster::Cluster& c) {
      study::RoaOptions mine = o;
      mine.threads = 1;
      study::DesignSet d;
      const std::vector<study::RoaEntry> split = study::AnalyseRegions(s, mine, &d, c);
      EXPECT_EQ(DesignsJson(d), DesignsJson(designs)) << "rank " << c.rank();
      if (!c.root()) return;
      EXPECT_EQ(study::RoaCsv(split), csv) << ranks << " ranks";
      EXPECT_EQ(json(split), reference) << ranks << " ranks";
    });
  }
}

TEST(ClusterTest, SweepOverRanksEqualsTheOneProcessSweep) {
  const scenario::Scenario s = scenario::ThesisScenario();
  const study::SweepResult one = study::RunSweep(s, 2, {}, 10.0);
  for (const int ranks : {2, 3}) {
    RunRanks(ranks, [&](const cluster::Cluster& c) {
      const study::SweepResult split = study::RunSweep(s, 1, {}, 10.0, c);
      if (!c.root()) return;
      EXPECT_EQ(study::SweepCsv(split), study::SweepCsv(one)) << ranks << " ranks";
      EXPECT_EQ(split.controller_ok, one.controller_ok);
      EXPECT_EQ(split.observer_ok, one.observer_ok);
      EXPECT_EQ(split.best_pair, one.best_pair);
      EXPECT_EQ(split.best_without_observer, one.best_without_observer);
    });
  }
}

}  // namespace
}  // namespace armctl
