"""fmpy's reading of FMI 3.0 model descriptions, for the tests.

    fmi3_descriptions.py XML...

For each file: fmpy reads it with every check it has (the FMI 3.0 XML
schema, variable names, model structure, the FMI 3.0 rules such as one
independent variable and unique value references), then prints, a line
each and fields separated by tabs (`-` for none): `file PATH`, each
problem (`problem TEXT`), `token TEXT`, `interfaces CS ME` (0 or 1), each
variable as fmpy sees it (`variable NAME TYPE VR CAUSALITY VARIABILITY
START UNIT DERIVATIVE_VR`, start as fmpy's text), and the model
structure (`output VR DEPENDENCY_VRS`, `derivative ...`, `initial ...`,
dependencies space-separated, `-` for none given).
"""

import sys

from fmpy.model_description import ValidationError, read_model_description


def main(paths):
    for path in paths:
        problems = []
        try:
            md = read_model_description(path, validate=True, validate_variable_names=True,
                                        validate_model_structure=True)
        except ValidationError as e:
            problems = [str(p) for p in e.problems]
            md = read_model_description(path, validate=False)
        variables = [
            [v.name, v.type, v.valueReference, v.causality, v.variability,
             None if v.start is None else str(v.start), v.unit,
             None if v.derivative is None else v.derivative.valueReference]
            for v in md.modelVariables
        ]

        def unknowns(items):
            return [[u.variable.valueReference,
                     None if u.dependencies is None else [d.valueReference for d in u.dependencies]]
                    for u in items]

        def text(x):
            return "-" if x is None else str(x)

        lines = [["file", path]]
        lines += [["problem", " ".join(p.split())] for p in problems]
        lines.append(["token", md.instantiationToken])
        lines.append(["interfaces", int(md.coSimulation is not None), int(md.modelExchange is not None)])
        lines += [["variable", *map(text, v)] for v in variables]
        for tag, items in [("output", md.outputs), ("derivative", md.derivatives),
                           ("initial", md.initialUnknowns)]:
            for vr, deps in unknowns(items):
                lines.append([tag, vr, "-" if deps is None else " ".join(map(str, deps))])
        for line in lines:
            print("\t".join(map(str, line)))

if __name__ == "__main__":
    main(sys.argv[1:])
