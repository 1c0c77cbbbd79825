"""The study's modelling choices in a designer's words (docs/model.md "Mobility and
performance index", "Dampers", "Legs"), for titles and the summary."""

OMEGA_AT_WORDS = {"stance_min": "mobility measured at the deepest compression",
                  "touchdown": "mobility measured at touchdown",
                  "stance_mean": "mobility averaged over stance"}
OMEGA_UNITS_WORDS = {"reach": "mobility per squared half reach of the leg",
                     "leg_length": "mobility in leg lengths"}
WEIGHTS_WORDS = {"signed": "mobility rewarded in the index (signed weights)",
                 "literal": "the paper's index as printed, e* + omega (mobility penalised)"}
DAMPING_WORDS = {"reflected": "damper sized from the leg's stiffness (reflected)",
                 "knee": "damper sized on the knee spring"}
NORMALIZATION_WORDS = {"touchdown": "every design as stiff at touchdown",
                       "knee": "every design with the same knee spring"}
#: option name -> its words per value
WORDS = {"omega_at": OMEGA_AT_WORDS, "omega_units": OMEGA_UNITS_WORDS, "weights": WEIGHTS_WORDS,
         "damping": DAMPING_WORDS, "normalization": NORMALIZATION_WORDS}
