// Reading short text (room numbers, landmark words) from small image crops with tesseract.
//
// One `TextReader` owns one tesseract engine (initialisation takes ~0.1 s: create one and reuse it).
// Not thread-safe: use one reader per thread. Tesseract's OpenMP threads slow small crops down
// about five times; with `OcrOptions::single_thread` (the default) the reader makes tesseract's
// OpenMP regions run on the calling thread, in-process, so OMP_THREAD_LIMIT=1 is no longer needed
// (it still works, and is harmless).
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace navstack {

struct OcrOptions {
  std::string tessdata_dir = "/usr/share/tesseract-ocr/5/tessdata";
  std::string language = "eng";
  std::string whitelist = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz";
  // Run OpenMP parallel regions on one thread (omp_set_max_active_levels(0)). This is process-wide:
  // it also serialises any other OpenMP code in the process (nothing else in Wayfinder uses OpenMP;
  // OpenCV uses TBB). A no-op when tesseract was built without OpenMP.
  bool single_thread = true;
  void Validate() const;  // throws wf::InputError naming the field
};

struct OcrResult {
  std::string text;         // whitespace removed
  float confidence = 0.0f;  // tesseract's mean word confidence, 0..100
};

class TextReader {
 public:
  // Throws wf::EnvironmentError when tesseract cannot load `language` from `tessdata_dir`.
  explicit TextReader(const OcrOptions& options = {});
  ~TextReader();
  TextReader(const TextReader&) = delete;
  TextReader& operator=(const TextReader&) = delete;

  // Reads one line of dark text on a light background. `gray` is CV_8UC1, ideally with a text height
  // of 20-40 pixels and a white margin.
  OcrResult ReadLine(const cv::Mat& gray);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navstack
