"""The measures of a finished run: tracking, encounters, seamanship, COLREGs scores.

One module per measure; the run summary and the campaign table both read them.
"""
