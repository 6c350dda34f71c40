#include "common_options.hpp"

namespace hf::cli {

CLI::Option* addOut(CLI::App& app, std::string& out, const std::string& metavar, const std::string& help)
{
    return option(app, "-o,--out", out, metavar, help);
}

void addClipSelection(CLI::App& app, ClipSelection& s, const std::string& listOption)
{
    app.add_option("CORPUS_DIR|CLIP", s.inputs)->required();
    option(app, listOption, s.clips, "LIST", "id list selecting the clips of a corpus folder (e.g. splits/train.txt)");
}

void addLandmarkInput(CLI::App& app, LandmarkInput& s, const std::string& metavar, const std::string& help,
                       const std::string& predictorHelp)
{
    option(app, "--landmarks", s.landmarks, metavar, help);
    addPredictor(app, s.predictor, predictorHelp);
}

CLI::Option* addPredictor(CLI::App& app, std::string& predictor, const std::string& help)
{
    return option(app, "--predictor", predictor, "FILE", help);
}

CLI::Option* addQuality(CLI::App& app, int& quality, const std::string& help)
{
    return option(app, "--quality", quality, "Q", help)->check(between(0, 50));
}

CLI::Option* addFeather(CLI::App& app, int& feather, const std::string& help)
{
    return option(app, "--feather", feather, "N", help)->check(atLeast(0));
}

speech2face::SpeechNormalisation SpeechNormalisationArgs::resolve() const
{
    speech2face::SpeechNormalisation n;
    n.cmn = audio::parseCmnMode(cmn);
    n.cvn = audio::resolveCvnMode(cvn, n.cmn);
    return n;
}

void addSpeechNormalisation(CLI::App& app, SpeechNormalisationArgs& s, bool window, const std::string& of)
{
    option(app, "--cmn", s.cmn, "MODE", "cepstral mean normalisation" + of + ": none, utterance or running")
        ->check(parsedBy(audio::parseCmnMode));
    if (window)
        option(app, "--cmn-window", s.window, "FRAMES", "window of running CMN and CVN")->check(atLeast(1));
    option(app, "--cvn", s.cvn, "MODE",
           "variance normalisation per coefficient" + of + ": auto (the kind of --cmn), none, utterance or running")
        ->check(parsedBy([](const std::string& m) { return m == "auto" || (audio::parseCvnMode(m), true); }));
}

CLI::Option* addNode(CLI::App& app, std::string& node)
{
    return option(app, "--node", node, "N", "only this node");
}

CLI::Option* addModes(CLI::App& app, int& modes, const std::string& help)
{
    return option(app, "--modes", modes, "K", help)->check(atLeast(1));
}

}  // namespace hf::cli
