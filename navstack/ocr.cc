#include "navstack/ocr.h"

#include <cctype>
#include <dlfcn.h>
#include <filesystem>

#include <tesseract/baseapi.h>

#include "common/error.h"

namespace navstack {

void OcrOptions::Validate() const {
  if (language.empty()) throw wf::InputError("ocr.language: must not be empty");
  if (!std::filesystem::exists(std::filesystem::path(tessdata_dir) / (language + ".traineddata"))) {
    throw wf::InputError("ocr.tessdata_dir = \"" + tessdata_dir + "\": no " + language +
                         ".traineddata there (install tesseract-ocr-" + language + ")");
  }
}

struct TextReader::Impl {
  tesseract::TessBaseAPI api;
};

namespace {

// Tesseract's LSTM opens an OpenMP region per time step; on one core the thread hand-offs cost more
// than the work (5 ms -> 25 ms a crop). OMP_THREAD_LIMIT is read once when libgomp loads, so it cannot
// be set from here; a maximum of zero active levels makes every region run on its caller, at any
// time. Looked up at run time: navstack does not link OpenMP itself, tesseract does (or does not).
void SerialiseOpenMp() {
  using SetLevels = void (*)(int);
  if (auto* set = reinterpret_cast<SetLevels>(dlsym(RTLD_DEFAULT, "omp_set_max_active_levels"))) set(0);
}

}  // namespace

TextReader::TextReader(const OcrOptions& options) : impl_(std::make_unique<Impl>()) {
  options.Validate();
  if (options.single_thread) SerialiseOpenMp();
  if (impl_->api.Init(options.tessdata_dir.c_str(), options.language.c_str(),
                      tesseract::OEM_LSTM_ONLY) != 0) {
    throw wf::EnvironmentError("tesseract could not initialise language " + options.language +
                               " from " + options.tessdata_dir);
  }
  impl_->api.SetPageSegMode(tesseract::PSM_SINGLE_LINE);
  impl_->api.SetVariable("tessedit_char_whitelist", options.whitelist.c_str());
  impl_->api.SetVariable("debug_file", "/dev/null");
  // Text is dark on light (the caller's contract). With inversion on, tesseract re-reads every line
  // whose confidence is low as white-on-black too: a second LSTM pass on most non-text candidates.
  impl_->api.SetVariable("tessedit_do_invert", "0");
}

TextReader::~TextReader() { impl_->api.End(); }

OcrResult TextReader::ReadLine(const cv::Mat& gray) {
  WF_DEMAND(gray.type() == CV_8UC1 && !gray.empty());
  cv::Mat g = gray.isContinuous() ? gray : gray.clone();
  impl_->api.SetImage(g.data, g.cols, g.rows, 1, static_cast<int>(g.step));
  impl_->api.SetSourceResolution(300);
  OcrResult r;
  std::unique_ptr<char[]> text(impl_->api.GetUTF8Text());
  if (text) {
    for (const char* c = text.get(); *c; ++c) {
      if (!std::isspace(static_cast<unsigned char>(*c))) r.text += *c;
    }
  }
  r.confidence = static_cast<float>(impl_->api.MeanTextConf());
  impl_->api.Clear();
  return r;
}

}  // namespace navstack
