# fpcell default configuration: one section per stage (each stage's issue adds its section).
# A --config file or a cell's process.yaml may set any of these keys (and no others);
# --set section.key=value overrides one key. Units are in the key names (_deg, _mm, _m, _s).
{}
