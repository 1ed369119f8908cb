// Content and style labels of clips, where a dataset has them (Bandai Namco): a JSON file beside
// each clip, "<stem>.json" = {"content": id, "style": id}, whose ids index the label names listed
// one per line in "<dataset>/cfg/content_label.txt" and "style_label.txt", <dataset> being the
// folder above the clip's folder. Label names carry their dataset ("dataset-2_normal"), so the
// label sets of different datasets stay apart.
#ifndef MIB_OFFLINE_CLIP_LABELS_H_
#define MIB_OFFLINE_CLIP_LABELS_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mib {

struct ClipLabels {
  std::string content;
  std::string style;
};

// Reads labels and collects the label sets of every dataset it has seen.
class ClipLabelCatalog {
 public:
  // The clip's labels, or nullopt when it has no label file beside it. Throws Error (naming the
  // file) for a label file that is malformed or whose ids have no name.
  std::optional<ClipLabels> read(const std::string& clip_path);

  // Adds the label sets of the clip's dataset without reading the clip's labels (nothing when
  // the dataset has no label lists). Reading the vocabulary from every clip of a data folder,
  // not only from one split's clips, gives the train and test datasets the same style one-hot.
  void add_dataset_of(const std::string& clip_path);

  // Every label name of every dataset seen so far, in order of first appearance (datasets in the
  // order of the clips read, names in file order): the style one-hot follows this order.
  const std::vector<std::string>& styles() const { return styles_; }
  const std::vector<std::string>& contents() const { return contents_; }

 private:
  struct Names {
    std::vector<std::string> contents, styles;
  };
  const Names& names_for(const std::string& dataset_dir);

  std::map<std::string, Names> datasets_;
  std::vector<std::string> styles_, contents_;
};

// Index of `name` in `names`, or -1.
int label_index(const std::vector<std::string>& names, const std::string& name);

}  // namespace mib

#endif  // MIB_OFFLINE_CLIP_LABELS_H_
