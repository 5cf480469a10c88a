//! The stable diagnostic codes of the front end (`R0xx`), one per distinct problem.
//!
//! Golden files and users' scripts match on these: never renumber, only append.

macro_rules! codes {
    ($($name:ident = $code:literal : $what:literal;)*) => {
        $(#[doc = $what] pub const $name: &str = $code;)*
        /// Every code with its one-line description, in numeric order.
        pub const ALL: &[(&str, &str)] = &[$(($code, $what)),*];
    };
}

codes! {
    UNKNOWN_MODULE = "R001": "an imported module file could not be found or read";
    UNKNOWN_IMPORT = "R002": "an imported name is not defined in the module";
    IMPORT_CYCLE = "R003": "files import each other in a cycle";
    IMPORT_CLASH = "R004": "a name is imported twice or clashes with a local item";
    DUPLICATE_ITEM = "R005": "two items of one file have the same name";
    MODEL_SELECTION = "R006": "no model, an unknown model, or several models without --model";
    DUPLICATE_NAME = "R007": "two declarations of one model or capsule share a name";
    UNKNOWN_NAME = "R008": "an expression reads a name that is not declared";
    UNKNOWN_UNIT = "R009": "a unit name is not known";
    UNKNOWN_FUNCTION = "R010": "a called function does not exist";
    FUNCTION_ARITY = "R011": "a function is called with the wrong number of arguments";
    RECURSIVE_FUNCTION = "R012": "a user function calls itself, directly or indirectly";
    PARAM_CYCLE = "R013": "parameters are defined from each other in a cycle";
    PARAM_NOT_CONSTANT = "R014": "a parameter (or other constant) reads time, a signal or a variable";
    UNKNOWN_KIND = "R015": "a declaration's kind is neither built in nor a known capsule";
    UNKNOWN_ARGUMENT = "R016": "a declaration has an argument its kind does not take";
    DUPLICATE_ARGUMENT = "R017": "an argument or law is given twice";
    CONFLICTING_ARGUMENTS = "R018": "arguments or laws that exclude each other are both given";
    MISSING_LAW = "R019": "an element has neither its linear argument nor a law";
    INVALID_LAW = "R020": "a law defines a variable its kind cannot define";
    NEEDS_MODULATED_KIND = "R021": "a plain element reads time, a signal or another element";
    MISSING_VALUE = "R022": "a capsule parameter or input has no default and no argument";
    SELF_INSTANTIATION = "R023": "a capsule instantiates itself, directly or indirectly";
    NESTING_TOO_DEEP = "R024": "capsules or function calls are nested too deeply";
    PORT_INSIDE_BONDS = "R025": "a capsule port has no inside bond or more than one";
    REVERSED_PORT_BOND = "R026": "a bond at a capsule port runs against the port's direction";
    PORT_OUTSIDE_BONDS = "R027": "a capsule instance's port is not bonded exactly once";
    INVALID_BOND_END = "R028": "a bond end does not name a bondable element or port";
    NAMED_CHAIN = "R029": "a named bond is a chain of more than one bond";
    SELF_BOND = "R030": "a bond runs from an element to itself";
    ONE_PORT_BONDS = "R031": "a one-port element is not bonded exactly once";
    TWO_PORT_BONDS = "R032": "a two-port element's ports are not each bonded exactly once";
    UNBONDED_JUNCTION = "R033": "a junction has no bonds";
    ORIENTATION = "R034": "a bond is drawn against the element's usual orientation (warning)";
    UNKNOWN_SETTING = "R035": "an experiment setting is not known (warning)";
    INVALID_SETTING = "R036": "an experiment setting has a value of the wrong kind";
    INVALID_SIGNAL = "R037": "a path names something that has no such variable";
    NOT_A_VALUE = "R038": "a name that is not a value (an element, bond, capsule) is read as one";
    WRONG_ITEM_KIND = "R039": "an item is used as something it is not (a model as a capsule, …)";
    PORT_IN_MODEL = "R040": "a model declares a power port";
    DUPLICATE_EXPERIMENT = "R041": "a model has more than one experiment block, or repeats a setting";
    NOT_CONSTANT_INITIAL = "R042": "an initial state value reads time, a signal or a variable";
    MODEL_TOO_LARGE = "R043": "a capsule instance would flatten past the model-size cap (elements, 16 per instance)";
    SHADOWED_NAME = "R044": "a bare `e`, `f`, `p` or `q` in a law names the element's variable, not the value of that name (warning)";
    HIDES_BUILTIN = "R046": "a declaration named `t` or `pi` hides time or π in its model or capsule (warning)";
    TIME_COLUMN_OUTPUT = "R047": "a model output named `t`, which would repeat the time column";
    BUILTIN_NAME = "R045": "a user function or capsule takes the name of a built-in function or element kind";
}
