// scripts/slurm/semap-array.sbatch on a real one-node Slurm cluster started
// here (Debian's slurm-wlm: slurmctld and slurmd in the foreground with a
// generated slurm.conf in a temporary folder, auth/none, no accounting):
// sbatch --array=1-N --wait runs every line of a manifest, and semap batch
// --collect gathers the same table as semap batch. Skips when slurm-wlm is
// not installed or the daemons do not come up.
#include <signal.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "support/batch_runs.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

bool Installed(const char* program) {
  return std::system(("command -v " + std::string(program) + " > /dev/null 2>&1").c_str()) == 0;
}

/// slurmctld and slurmd of a one-node cluster in `dir`, stopped (by pid) on destruction.
class OneNodeCluster {
 public:
  explicit OneNodeCluster(const fs::path& dir) : dir_(dir) {
    const int port = 20000 + static_cast<int>(::getpid() % 20000) * 2;
    fs::create_directories(dir / "state");
    fs::create_directories(dir / "spool");
    const std::string d = dir.string(), user = std::getenv("USER") ? std::getenv("USER") : "root";
    test::WriteText(d + "/slurm.conf",
                    "ClusterName=semaptest\nSlurmctldHost=localhost\nSlurmUser=" + user + "\nSlurmdUser=" + user +
                        "\nAuthType=auth/none\nCredType=cred/none\nSlurmctldPort=" + std::to_string(port) +
                        "\nSlurmdPort=" + std::to_string(port + 1) + "\nStateSaveLocation=" + d +
                        "/state\nSlurmdSpoolDir=" + d + "/spool\nSlurmctldPidFile=" + d +
                        "/ctld.pid\nSlurmdPidFile=" + d + "/d.pid\nProctrackType=proctrack/linuxproc\n"
                        "TaskPlugin=task/none\nSchedulerType=sched/builtin\nSelectType=select/cons_tres\n"
                        "SelectTypeParameters=CR_Core\nReturnToService=2\nMpiDefault=none\nMailProg=/bin/true\n"
                        "JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n"
                        "SlurmctldLogFile=" + d + "/ctld.log\nSlurmdLogFile=" + d + "/d.log\n"
                        "NodeName=node1 NodeHostname=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=500 State=UNKNOWN\n"
                        "PartitionName=debug Nodes=node1 Default=YES MaxTime=INFINITE State=UP\n");
    ::setenv("SLURM_CONF", (d + "/slurm.conf").c_str(), 1);
    ctld_ = Start("slurmctld -D -c -f " + d + "/slurm.conf", d + "/ctld.out");
    std::this_thread::sleep_for(std::chrono::seconds(2));
    slurmd_ = Start("slurmd -D -N node1 -f " + d + "/slurm.conf", d + "/d.out");
    for (int i = 0; i < 40 && !up_; ++i) {  // up to 20 s
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      up_ = std::system("sinfo -h -o %t 2>/dev/null | grep -q idle") == 0;
    }
  }
  ~OneNodeCluster() {
    for (const pid_t pid : {slurmd_, ctld_}) {
      if (pid > 0) ::kill(pid, SIGTERM);
    }
    std::this_thread::sleep_for(std::chrono::seconds(1));
    ::unsetenv("SLURM_CONF");
  }
  bool up() const { return up_; }
  std::string Logs() const { return test::ReadText((dir_ / "ctld.log").string()) + test::ReadText((dir_ / "d.log").string()); }

 private:
  /// Starts `command` in the background; returns its pid.
  static pid_t Start(const std::string& command, const std::string& log) {
    const std::string pid_file = log + ".pid";
    if (std::system((command + " > '" + log + "' 2>&1 & echo $! > '" + pid_file + "'").c_str()) != 0) return -1;
    return static_cast<pid_t>(std::stol(test::ReadText(pid_file)));
  }

  fs::path dir_;
  pid_t ctld_ = -1, slurmd_ = -1;
  bool up_ = false;
};

TEST(BatchSlurm, ArrayJobOnAOneNodeClusterThenCollectGivesTheBatchTable) {
  for (const char* p : {"slurmctld", "slurmd", "sbatch", "sinfo"}) {
    if (!Installed(p)) GTEST_SKIP() << p << " is not installed (apt-get install slurm-wlm)";
  }
  test::TempDir dir("batch_slurm_cluster");
  OneNodeCluster cluster(dir.path() / "cluster");
  if (!cluster.up()) GTEST_SKIP() << "the one-node Slurm cluster did not come up:\n" << cluster.Logs();
  const std::string manifest = test::WriteBatch(dir.path().string(), 3);
  std::string out, err;
  ASSERT_EQ(test::RunSemap("batch " + manifest + " -j 2 -q --summary " + dir / "batch.csv", &out, &err), 0) << err;
  fs::remove_all(dir / "out");
  const std::string script = std::string(SEMAP_SOURCE_DIR) + "/scripts/slurm/semap-array.sbatch";
  const std::string submit = "cd '" + dir.path().string() + "' && SEMAP=" + SEMAP_BINARY +
                             " timeout 180 sbatch --wait --array=1-3 --cpus-per-task=1 " + script +
                             " runs.txt > sbatch.out 2>&1";
  ASSERT_EQ(std::system(submit.c_str()), 0) << test::ReadText(dir / "sbatch.out") << cluster.Logs();
  for (int k = 1; k <= 3; ++k) EXPECT_TRUE(fs::exists(dir / ("out/seq" + std::to_string(k) + "/summary.json"))) << k;
  ASSERT_EQ(test::RunSemap("batch " + manifest + " --collect --summary " + dir / "slurm.csv", &out, &err), 0) << err;
  const test::Table slurm = test::ReadTable(dir / "slurm.csv");
  EXPECT_EQ(slurm.size(), 4u);
  EXPECT_EQ(test::WithoutTimings(slurm), test::WithoutTimings(test::ReadTable(dir / "batch.csv")));
}

}  // namespace
}  // namespace semap
