// The torch-free parts of the FusionNet interface (rovar/learned/fusion_model.hpp).
#include <cmath>

#include "rovar/learned/fusion_model.hpp"

namespace rovar::learned {

bool FusionNetConfig::IsValid(std::string* error) const {
  const char* why = nullptr;
  if (kind != "rovar" && kind != "bb") {
    why = "kind must be rovar or bb";
  } else if (kind == "bb" && anchor_selection) {
    why = "the black box (bb) takes every anchor: anchor_selection must be false";
  } else if (anchor_slots < 3 || anchor_slots > 16) {
    why = "anchor_slots must be in [3, 16]";
  } else if (conv_channels < 1 || embed < 4 || lstm_hidden < 4 || lstm_layers < 1) {
    why = "conv_channels >= 1, embed >= 4, lstm_hidden >= 4 and lstm_layers >= 1";
  }
  if (why == nullptr) return true;
  if (error) *error = std::string("FusionNetConfig: ") + why;
  return false;
}

bool TrainOptions::IsValid(std::string* error) const {
  const char* why = nullptr;
  if (max_epochs < 1 || sequence_length < 2 || batch_size < 1) {
    why = "max_epochs >= 1, sequence_length >= 2 and batch_size >= 1";
  } else if (!(learning_rate > 0.0) || !std::isfinite(learning_rate)) {
    why = "learning_rate must be finite and > 0";
  } else if (l2_warmup_epochs < 0 || patience < 1) {
    why = "l2_warmup_epochs >= 0 and patience >= 1";
  } else if (!(attention_supervision >= 0.0) || !std::isfinite(attention_supervision)) {
    why = "attention_supervision must be finite and >= 0";
  }
  if (why == nullptr) return true;
  if (error) *error = std::string("TrainOptions: ") + why;
  return false;
}

}  // namespace rovar::learned
