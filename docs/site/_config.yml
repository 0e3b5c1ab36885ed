# Jupyter Book 1.x configuration of the course website (`make site`; see maneuverlib/course/site.py,
# which stages the pages, writes _toc.yml from the notebooks that exist and runs the build).
# The site must work with no network: MathJax 3 is served from the site itself, no widget script
# is loaded (explorers are shown as their static figure) and no launch, comment or analytics button
# points outside.
title: Ship maneuverability
author: the course team
copyright: ""
only_build_toc_files: true
exclude_patterns: [_build, "**.ipynb_checkpoints"]
execute:
  execute_notebooks: "off"   # site.py has executed every notebook already (each in a fresh kernel)
parse:
  myst_enable_extensions: [colon_fence, dollarmath, amsmath]
  myst_dmath_double_inline: true
html:
  favicon: favicon.svg   # docs/site/favicon.svg, copied beside this file by site.py
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true
launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: ""
  jupyterhub_url: ""
  thebe: false
  colab_url: ""
  deepnote_url: ""
repository:
  url: ""
sphinx:
  # The API reference (docs/site/api.md) is generated from the library's numpydoc docstrings.
  extra_extensions: [sphinx.ext.autodoc, sphinx.ext.napoleon]
  config:
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
    autodoc_typehints: description
    autodoc_member_order: bysource
    # The folder _extra/ is copied to the site's root as it is (not scanned for scripts like _static/);
    # Sphinx puts mathjax_path under _static/, hence the ../
    html_extra_path: ["_extra"]
    mathjax_path: ../mathjax3/tex-mml-chtml.js
    nb_ipywidgets_js: {}
    # Markdown that a notebook displays (the M3 summary) is parsed like the cells, math included.
    nb_render_markdown_format: myst
    html_show_copyright: false
    html_show_sphinx: false
