/// `sintertwin study FILE`: a validation or application study of the thesis (configs/studies/*.yaml): the
/// study's transfer point under each option by DEM replicates, the spread over replicates, the thesis's
/// statements beside ours with verdicts; printed, and written as study.h5, study.csv, study.html and the
/// study's section of the validation page (validation.md).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "app/commands.hpp"
#include "app/interrupt.hpp"
#include "core/atomic_file.hpp"
#include "coupling/dem_source.hpp"
#include "study/study.hpp"

namespace st::app {

void add_study(CLI::App& app, std::function<int()>& action, std::shared_ptr<coupling::DemContext> dem, bool* quiet) {
  struct Options {
    std::vector<std::string> files, sets, matrix, only;
    std::string out, page;
  };
  auto o = std::make_shared<Options>();
  auto* c = app.add_subcommand("study", "run validation or application studies of the thesis (configs/studies/*.yaml): options by DEM replicates, "
                                        "the thesis's statements beside ours; HDF5, CSV, HTML and the validation page");
  c->add_option("files", o->files, "study YAML files (several: each in turn)")->required();
  c->add_option("--out", o->out, "output directory (default results/study-<file stem>; with several files: DIR/<file stem>)");
  c->add_option("--set", o->sets, "override a key of the study's flowsheet in every option: unit.key=value (repeatable)");
  c->add_option("--matrix", o->matrix, "merge key=value into the study's DEM matrix keys, e.g. particles=60 for a quick look (repeatable)");
  c->add_option("--options", o->only, "run only these options (labels), e.g. --options \"no turbine\" --options \"30 rpm\" (repeatable)");
  c->add_option("--cache", dem->cache_dir, "DEM matrix cache directory (default: <flowsheet stem>.dem-cache beside the flowsheet); "
                                           "a study that stopped resumes from the options it cached");
  c->add_option("--validation-page", o->page, "also write the validation page (Markdown) of these studies, e.g. docs/validation.md");
  c->add_flag("--quiet", *quiet, "print nothing on success");
  c->callback([&action, o, dem, quiet]() {
    action = [o, dem, quiet]() {
      std::vector<study::StudyDefinition> defs;
      for (const std::string& f : o->files) {  // every file checked first
        defs.push_back(study::StudyDefinition::load(f, o->sets, o->matrix));
        try {
          defs.back().select(o->only);
        } catch (const std::invalid_argument& e) {
          std::cerr << "error: " << e.what() << "\n";
          return 2;
        }
      }
      std::vector<study::StudyResult> results;
      for (const study::StudyDefinition& s : defs) {
        std::string command = "sintertwin study " + s.file;
        for (const std::string& x : o->sets) command += " --set \"" + x + "\"";
        for (const std::string& x : o->matrix) command += " --matrix " + x;
        for (const std::string& x : o->only) command += " --options \"" + x + "\"";
        if (!dem->cache_dir.empty()) command += " --cache " + dem->cache_dir;
        if (!*quiet) std::cerr << "study " << s.file << ": " << s.title << "\n";
        // Ctrl-C checkpoints the running DEM replicates (beside the matrix files in the cache) and stops;
        // the same command resumes: the options already built from the cache, the interrupted replicates
        // from their checkpoints
        const InterruptGuard guard;
        study::StudyResult r;
        try {
          r = study::run_study(s, *dem, [&](const std::string& line) {
            if (!*quiet) std::cerr << "\n" << line << "\n";
          });
        } catch (const coupling::BuildInterrupted& e) {
          std::cerr << "\n";
          std::cout << e.what() << "\nContinue with: " << command << "\n";
          return 1;
        }
        r.command = command;
        const std::filesystem::path base = o->out.empty() ? std::filesystem::path("results") : std::filesystem::path(o->out);
        const std::string out =
            o->out.empty() ? (base / ("study-" + s.name)).string() : (defs.size() > 1 ? (base / s.name).string() : o->out);
        core::StagedOutput staged(out);
        study::write_study_h5(staged.path("study.h5"), r);
        study::write_study_csv(staged.path("study.csv"), r);
        study::write_study_html(staged.path("study.html"), r);
        core::write_file_atomically(staged.path("validation.md"), [&](std::ostream& os) { study::write_validation_section(os, r); });
        staged.commit();
        if (!*quiet) {
          std::cerr << "\n";
          study::print_study(std::cout, r);
          std::cout << "\nResults written to " << out << "/\n\n";
        }
        results.push_back(std::move(r));
      }
      if (!o->page.empty())
        core::write_file_atomically(o->page, [&](std::ostream& os) { study::write_validation_page(os, results); });
      return 0;
    };
  });
}

}  // namespace st::app
