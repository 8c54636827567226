# The RF module (paper Sec. 4.2.1): epochs, multilateration, RF features, the anchor
# selector (classifier chain), NLoS identification, and the measurement report.
target_sources(rovar_core PRIVATE
  epochs.cpp
  multilateration.cpp
  rf_features.cpp
  selector_chain.cpp
  anchor_selector.cpp
  selector_training.cpp
  nlos_classifier.cpp
  nlos_eval.cpp
  rf_report.cpp
  rf_report_sim.cpp
  rf_report_format.cpp
)
