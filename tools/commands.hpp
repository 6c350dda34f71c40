// The subcommands of `hierface`, one cmd_<name>.cpp each. Each takes the
// arguments after its name and returns the exit status; errors are thrown
// (hf::Error → exit 1, cli::UsageError → exit 2) and printed by main.
#pragma once

namespace hf::cli {

int runFeatures(int argc, char** argv);
int runSpeech(int argc, char** argv);
int runSynthetic(int argc, char** argv);
int runTrack(int argc, char** argv);
int runBuild(int argc, char** argv);
int runDetail(int argc, char** argv);
int runUpgrade(int argc, char** argv);
int runInspect(int argc, char** argv);
int runModes(int argc, char** argv);
int runAnalyse(int argc, char** argv);
int runJudge(int argc, char** argv);
int runRender(int argc, char** argv);
int runResynth(int argc, char** argv);
int runSynth(int argc, char** argv);
int runSelect(int argc, char** argv);
int runEval(int argc, char** argv);
int runRedub(int argc, char** argv);
int runMcgurk(int argc, char** argv);
// hierface mcgurk's subcommands (cmd_mcgurk.cpp dispatches)
int runMcgurkStimuli(int argc, char** argv);
int runMcgurkAnalyse(int argc, char** argv);

}  // namespace hf::cli
