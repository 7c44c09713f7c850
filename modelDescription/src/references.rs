//! The publications the models' defaults come from, cited by short key (`[Riazian &
//! Zarkandy]`) in the models' notes and in the READMEs. Written as the documents give them;
//! what a document does not print (authors, year, venue) is said to be missing rather than
//! guessed. The README's References section lists the same entries.

/// A publication and the key it is cited by.
pub struct Reference {
    /// Cited as `[key]`.
    pub key: &'static str,
    pub text: &'static str,
}

pub const REFERENCES: &[Reference] = &[
    Reference {
        key: "Riazian & Zarkandy",
        text: "A. Riazian, S. Zarkandy (Ayandegan Institute of Higher Education, Tonekabon, \
               Iran), \"Application of semi-active suspension system with friction damper and \
               electromagnetic drive on motorcycles\", pp. 55-64; year and venue not given in \
               the document.",
    },
    Reference {
        key: "Guglielmino 2008",
        text: "E. Guglielmino, T. Sireteanu, C. W. Stammers, G. Ghita, M. Giuclea, \
               Semi-active Suspension Control, Springer, 2008, chapter 7 \"Case Studies\" \
               (the chapter text itself names neither the book nor its authors). The chapter \
               credits its studies to: friction damper (section 7.4) E. Guglielmino, \
               K. A. Edge, \"Controlled friction damper for vehicle applications\", Control \
               Engineering Practice 12(4), 431-443 (Elsevier, 2003); seat (section 7.5) \
               E. Guglielmino, C. W. Stammers, D. Stancioiu, T. Sireteanu, R. Ghigliazza, \
               \"Hybrid variable structure-fuzzy control of a magnetorheological damper for a \
               seat suspension\", International Journal of Vehicle Autonomous Systems 3(1) \
               (Inderscience, 2005); truck (section 7.6) G. Tsampardoukas, C. W. Stammers, \
               E. Guglielmino, \"Hybrid balance control of a magnetorheological truck \
               suspension\", Journal of Sound and Vibration (accepted for publication).",
    },
    Reference {
        key: "Full vehicle",
        text: "\"Modelling and Simulation of Full Vehicle Model with Variable Damper \
               Controlled Semi-Active Suspension System\"; authors, year and venue not given \
               in the document.",
    },
    Reference {
        key: "Zamahsari 2010",
        text: "Mohamad Haniff bin Zamahsari, \"Studies and Simulations of Semi-active Vehicle \
               Suspension Systems\", B.Eng. (Hons) Mechanical Engineering thesis, Universiti \
               Teknologi PETRONAS, November 2010.",
    },
    Reference {
        key: "Ceiling algorithm",
        text: "\"Performance comparison between semi-active suspension and passive \
               suspension based on ceiling algorithm\"; authors, year and venue not given in \
               the document.",
    },
];

/// The references a text cites (by `[key]`), in the order of [`REFERENCES`].
pub fn cited_in(text: &str) -> Vec<&'static Reference> {
    REFERENCES
        .iter()
        .filter(|r| text.contains(&format!("[{}]", r.key)))
        .collect()
}
