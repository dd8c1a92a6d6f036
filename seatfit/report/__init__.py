"""The report: Markdown/HTML pages and matplotlib figures made from stored records.

Pure code (no files): :mod:`.data` derives labels and the measurement of a fit,
:mod:`.tables` and :mod:`.figures` make tables and SVG figures, :mod:`.document` puts
them in order and :mod:`.render` writes Markdown and self-contained HTML. The report
stage (``seatfit.stages.report``) reads the store and writes the files.
"""
