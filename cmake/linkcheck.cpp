// Nothing: facerig_<stage>_linkcheck links one stage's whole archive into a shared library
// with --no-undefined, so every symbol the stage uses must come from the stages it declares.
